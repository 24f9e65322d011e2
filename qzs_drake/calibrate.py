"""``python -m qzs_drake.calibrate``: see qzs_drake.apps.calibrate."""

import sys

from qzs_drake.apps.calibrate import main

if __name__ == "__main__":
    sys.exit(main())
