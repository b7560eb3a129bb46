"""Old name of :mod:`biobiped.cli.curves` (the command line is a package now): this module *is*
that one, so attributes set here are set there."""
import sys

from .cli import curves as _module

sys.modules[__name__] = _module
