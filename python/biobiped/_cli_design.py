"""Old name of :mod:`biobiped.cli.optimize` (the command line is a package now): this module *is*
that one, so attributes set here are set there."""
import sys

from .cli import optimize as _module

sys.modules[__name__] = _module
