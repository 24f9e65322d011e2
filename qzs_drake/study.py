"""``python -m qzs_drake.study``: see :mod:`qzs_drake.apps.study`."""

import sys

from qzs_drake.apps.study import main

if __name__ == "__main__":
    sys.exit(main())
