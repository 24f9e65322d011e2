"""``python -m qzs_drake.compare``: see :mod:`qzs_drake.apps.compare`."""

import sys

from qzs_drake.apps.compare import main

if __name__ == "__main__":
    sys.exit(main())
