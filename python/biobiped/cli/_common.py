"""What every command of the ``biobiped`` command line shares: the user-error exception and
the checks of output folders and of matplotlib. Command modules import from here, never from
the package itself, so the command line has no import cycle."""
from __future__ import annotations

import contextlib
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


def load_model_option(name, option="--model"):
    """The model file or shipped model ``name`` (:func:`biobiped.model.load_model`) given by
    ``option``; CLIError naming the option if it is missing or cannot be read."""
    from ..model import load_model
    try:
        return load_model(name)
    except FileNotFoundError:
        raise CLIError(f"{option}: no model file or shipped model {name!r}") from None
    except (OSError, ValueError) as e:
        raise CLIError(f"{option}: {e}") from None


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


@contextlib.contextmanager
def scheduler_executor(scheduler, threads, timeout):
    """The executor of ``--scheduler`` (None: none, the C threads): a Dask cluster's at
    tcp://HOST:PORT, or a LocalCluster of ``threads`` worker processes for 'local', closed on
    exit. CLIError if Dask is missing or the scheduler does not answer within ``timeout`` s."""
    if scheduler is None:
        yield None
        return
    try:
        import distributed
    except ImportError:
        raise CLIError("--scheduler needs Dask: pip install biobiped[dask]") from None
    cluster = client = None
    try:
        if scheduler == "local":
            cluster = distributed.LocalCluster(n_workers=threads or os.cpu_count(),
                                               threads_per_worker=1, processes=True,
                                               dashboard_address=None)
            client = distributed.Client(cluster)
        else:
            try:
                client = distributed.Client(scheduler, timeout=timeout)
            except (OSError, TimeoutError, ValueError, TypeError) as e:
                raise CLIError(f"--scheduler: cannot reach {scheduler!r}: "
                               f"{e or type(e).__name__}") from None
        yield client.get_executor()
    finally:
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()


def check_batch_args(args):
    """The options of a batch command (sweep, ablate) that have ranges: --duration, --threads,
    --chunk, --scheduler-timeout, --scheduler; CLIError naming the first that is out of range."""
    if not (0.0 < args.duration <= 3600.0):
        raise CLIError(f"--duration: expected simulated seconds > 0 and <= 3600, got "
                       f"{args.duration:g}")
    if args.threads is not None and args.threads < 1:
        raise CLIError(f"--threads: expected an int >= 1, got {args.threads}")
    if args.chunk is not None and args.chunk < 1:
        raise CLIError(f"--chunk: expected an int >= 1, got {args.chunk}")
    timeout = args.scheduler_timeout
    if not (0.0 < timeout <= 3600.0):
        raise CLIError(f"--scheduler-timeout: expected seconds > 0 and <= 3600, got {timeout:g}")
    if args.scheduler is not None and not args.scheduler.strip():
        raise CLIError("--scheduler: expected tcp://HOST:PORT or 'local', got ''")


def add_batch_args(p, scheduler_timeout):
    """The options every batch command shares: --duration, --threads, --scheduler,
    --scheduler-timeout, --chunk, --checkpoint, --json."""
    p.add_argument("--duration", type=float, default=10.0, help="simulated seconds per run")
    p.add_argument("--threads", type=int, default=None,
                   help="C threads (default: every core); with --scheduler local, workers")
    p.add_argument("--scheduler", default=None, metavar="tcp://HOST:PORT",
                   help="a Dask scheduler to run on, or 'local' for a LocalCluster")
    p.add_argument("--scheduler-timeout", type=float, default=scheduler_timeout,
                   metavar="SECONDS", help="how long to wait for the scheduler to answer "
                   f"(default {scheduler_timeout:g})")
    p.add_argument("--chunk", type=int, default=None, help="runs per task and checkpoint")
    p.add_argument("--checkpoint", default=None, metavar="FILE",
                   help="save finished chunks to FILE (.npz) and resume from it")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
