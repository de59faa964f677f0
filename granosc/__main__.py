"""``python -m granosc``."""

import sys

from .cli import main

sys.exit(main())
