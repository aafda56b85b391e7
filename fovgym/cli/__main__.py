"""``python -m fovgym.cli``: the ``fovgym`` command."""

import sys

from fovgym.cli import main

sys.exit(main())
