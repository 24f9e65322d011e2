"""``python -m qzs_drake.linearize``: see qzs_drake.apps.linearize."""

import sys

from qzs_drake.apps.linearize import main

if __name__ == "__main__":
    sys.exit(main())
