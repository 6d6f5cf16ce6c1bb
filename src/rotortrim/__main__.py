"""``python -m rotortrim``: the command line (see :mod:`rotortrim.cli.main`)."""

import sys

from rotortrim.cli.main import main

sys.exit(main())
