"""``python -m tripod.cli``: the same as the ``tripod`` console script (:func:`tripod.cli.main`)."""

import sys

from tripod.cli import main

if __name__ == "__main__":
    sys.exit(main())
