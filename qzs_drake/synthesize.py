"""``python -m qzs_drake.synthesize``: see ``qzs_drake.apps.synthesize``."""

from qzs_drake.apps.synthesize import main

if __name__ == "__main__":
    raise SystemExit(main())
