"""``python -m clarc``: the command line (the session starts its agents' processes this way)."""

import sys

from clarc.cli import main

sys.exit(main())
