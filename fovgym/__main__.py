"""``python -m fovgym``: the ``fovgym`` command (:mod:`fovgym.cli`)."""

import sys

from fovgym.cli import main

sys.exit(main())
