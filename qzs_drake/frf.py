"""``python -m qzs_drake.frf``: see ``qzs_drake.apps.frf``."""

from qzs_drake.apps.frf import main

if __name__ == "__main__":
    raise SystemExit(main())
