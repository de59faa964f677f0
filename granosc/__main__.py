"""``python -m granosc``."""

from .cli import entry

entry()
