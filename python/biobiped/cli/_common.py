"""What every command of the ``biobiped`` command line shares: the user-error exception and
the checks of output folders and of matplotlib. Command modules import from here, never from
the package itself, so the command line has no import cycle."""
from __future__ import annotations

import importlib.util
import math
import os
import re

DEG = math.pi / 180.0


class CLIError(Exception):
    """A user error: printed as one line, exit status 2."""


def out_dir(path):
    """The folder ``path``, created if needed; CLIError if it cannot be written."""
    if os.path.exists(path) and not os.path.isdir(path):
        raise CLIError(f"--out: {path!r} exists and is not a directory")
    try:
        os.makedirs(path, exist_ok=True)
    except OSError as e:
        raise CLIError(f"--out: cannot create {path!r}: {e.strerror}") from None
    if not os.access(path, os.W_OK):
        raise CLIError(f"--out: {path!r} is not writable")
    return path


def need_matplotlib():
    """CLIError unless matplotlib can be imported."""
    if importlib.util.find_spec("matplotlib") is None:
        raise CLIError("needs matplotlib to draw the figures: pip install matplotlib")


def finite_float(option):
    """An argparse type: a finite float, else an error naming ``option``."""
    import argparse

    def parse(text):
        try:
            v = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
        if not math.isfinite(v):
            raise argparse.ArgumentTypeError(f"must be a finite number of degrees, got {text!r}")
        return v
    parse.__name__ = option
    return parse


def plain(text):
    """The first paragraph of a docstring as plain text for --help: reStructuredText's
    ``literals`` and :role:`targets` lose their markup, lines are joined."""
    first = text.strip().split("\n\n")[0]
    first = re.sub(r":\w+:`~?([^`]*)`", r"\1", first)
    first = re.sub(r"``([^`]*)``", r"\1", first)
    return " ".join(first.split())
