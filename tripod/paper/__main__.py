"""``python -m tripod.paper --report``: print the errata evidence (:func:`tripod.paper.reporting.main`)."""

import sys

from tripod.paper.reporting import main

sys.exit(main())
