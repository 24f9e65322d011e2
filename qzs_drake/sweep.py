"""``python -m qzs_drake.sweep``: see ``qzs_drake.apps.sweep``."""

from qzs_drake.apps.sweep import main

if __name__ == "__main__":
    raise SystemExit(main())
