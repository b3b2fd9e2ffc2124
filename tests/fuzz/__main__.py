"""``python -m tests.fuzz``: the long differential run (see ``longrun.py``)."""

import sys

from .longrun import main

sys.exit(main())
