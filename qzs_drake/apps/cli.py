"""One runner and one error policy for every ``python -m qzs_drake.<command>`` program.

Exit status (the same for every command; classes in :mod:`qzs_drake.errors`):

====  =====================================================================================
0     done
2     bad input or a bad output path (:class:`~qzs_drake.errors.InputError`, and argparse's
      own usage errors); the message names the culprit: file, line, key, flag or bound
3     the computation failed (:class:`~qzs_drake.errors.ComputationError`): what, where,
      the simulation time and the state; also any unexpected error (a bug), reported as
      "internal error" with its type
130   interrupted (Ctrl-C): one line ``<prog>: interrupted``; whatever the command had
      finished and promised to keep (e.g. the sweep's finished rows) is written first
====  =====================================================================================

Long runs show a tqdm progress bar with an ETA on stderr when stderr is a terminal or with
``--progress`` (:func:`progress_bar`; ``-q`` turns it off; without tqdm installed, no bar).
``-v`` / ``-vv`` send the library's ``qzs_drake`` logger to stderr (info / debug); the
library itself never prints and is silent by default.  No traceback is printed unless
``--debug`` is on the command line (numpy's RuntimeWarnings,
e.g. overflow in a diverging simulation, are shown only with ``--debug`` too).

API (small on purpose; new commands use exactly this)::

    from qzs_drake.apps.cli import add_common_flags, finite_float, run_command

    def build_parser():
        p = argparse.ArgumentParser(prog="python -m qzs_drake.mycmd")
        p.add_argument("--mass-kg", type=finite_float(low=0.0))   # refuses nan/inf/<=0, names the flag
        add_common_flags(p, progress=True)                         # --debug, -v, --version (--progress)
        return p

    def _main(argv):                 # parse, compute, write; raise InputError / ComputationError
        args = build_parser().parse_args(argv)
        ...
        return 0

    def main(argv=None) -> int:
        return run_command(_main, argv, prog="python -m qzs_drake.mycmd")

``run_command`` also makes Ctrl-C quiet in worker processes (a forked worker inherits a
SIGINT handler that exits it silently; give spawned pools ``initializer=quiet_worker``).
"""

from __future__ import annotations

import argparse
import logging
import math
import os
import signal
import sys
import traceback
import warnings

from qzs_drake import __version__
from qzs_drake.errors import EXIT_COMPUTATION, EXIT_INPUT, EXIT_INTERRUPTED, QzsError
from qzs_drake.json_data import json_ready
from qzs_drake.output_paths import OutputTransaction, probe_output_file

DEBUG_FLAG = "--debug"
PROGRESS_FLAG = "--progress"


def add_amplitude_flags(group, default_mm_pk_pk: float = 0.5, what: str = "excitation"):
    """``--amplitude-mm-pk-pk`` / ``--amplitude-mm`` (one or the other) of a sine displacement of the
    excitation node, each a finite number checked at the flag; :func:`amplitude_m_from_flags` reads them."""
    amp = group.add_mutually_exclusive_group()
    amp.add_argument("--amplitude-mm-pk-pk", type=finite_float(low=0.0, high=1e4),
                     help=f"{what} displacement, peak-to-peak (mm); default {default_mm_pk_pk:g}")
    amp.add_argument("--amplitude-mm", type=finite_float(low=0.0, high=5e3),
                     help=f"{what} displacement amplitude, 0-to-peak (mm)")
    return amp


def amplitude_m_from_flags(args, default_mm_pk_pk: float = 0.5) -> float:
    """The 0-pk amplitude (m) the flags of :func:`add_amplitude_flags` give."""
    if args.amplitude_mm is not None:
        return args.amplitude_mm * 1e-3
    pk_pk = default_mm_pk_pk if args.amplitude_mm_pk_pk is None else args.amplitude_mm_pk_pk
    return 0.5 * pk_pk * 1e-3


def add_common_flags(parser: argparse.ArgumentParser, *, progress: bool = False) -> argparse.ArgumentParser:
    """Add the flags every command shares (``--debug``: show tracebacks; ``-v``; ``--version``)
    and, with ``progress=True`` (commands with long runs), ``--progress``: a progress bar even
    when stderr is not a terminal; returns ``parser``."""
    parser.add_argument(DEBUG_FLAG, action="store_true",
                        help="on an error, print the Python traceback as well as the message")
    parser.add_argument("-v", "--verbose", action="count", default=0,
                        help="log the library's steps to stderr (the qzs_drake logger; -v info, -vv debug)")
    parser.add_argument("--version", action="version", version=f"qzs_drake {__version__}")
    if progress:
        parser.add_argument(PROGRESS_FLAG, action="store_true",
                            help="a progress bar with an ETA on stderr (default: when stderr is a terminal; -q turns "
                                 "it off; needs tqdm: pip install 'qzs_drake[progress]', else no bar)")
    return parser


def add_output_flags(parser: argparse.ArgumentParser, *, json_what: str, plot_what: str | None = None,
                     quiet_help: str = "no table"):
    """The "output" group of a command that writes one document and maybe one figure.

    ``--json OUT.json`` (``'-'``: stdout), ``--plot OUT.png`` (when ``plot_what`` is given;
    the suffix picks the format) and ``-q`` / ``--quiet``.  Check them before computing with
    :func:`probe_output_flags`.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The command's parser.
    json_what : str
        What the JSON holds, for the help ("the rows": "write the rows as JSON ('-': stdout)").
    plot_what : str, optional
        What the plot draws, for the help; None: no ``--plot`` flag.
    quiet_help : str
        The help of ``--quiet`` (what it silences).

    Returns
    -------
    argparse._ArgumentGroup
        The group, for commands that add more output flags to it.

    Examples
    --------
    >>> p = argparse.ArgumentParser(prog="demo")
    >>> _ = add_output_flags(p, json_what="the rows", plot_what="the curves")
    >>> args = p.parse_args(["--json", "-", "-q"])
    >>> args.json, args.plot, args.quiet
    ('-', None, True)
    """
    g = parser.add_argument_group("output")
    g.add_argument("--json", metavar="OUT.json", help=f"write {json_what} as JSON ('-': stdout)")
    if plot_what is not None:
        g.add_argument("--plot", metavar="OUT.png", help=f"draw {plot_what} (.png, .pdf, .svg ...)")
    g.add_argument("-q", "--quiet", action="store_true", help=quiet_help)
    return g


def write_json_flag(args: argparse.Namespace, doc: dict, indent: int = 1) -> None:
    """Write ``doc`` (made plain by :func:`qzs_drake.json_data.json_ready`) where ``--json``
    says: a file, written whole or not at all, or stdout for ``'-'``; nothing without it."""
    import json

    if not getattr(args, "json", None):
        return
    text = json.dumps(json_ready(doc), indent=indent, allow_nan=False) + "\n"
    if args.json == "-":
        sys.stdout.write(text)
        return
    with OutputTransaction() as tx:
        tx.write_text(args.json, text)


def probe_output_flags(args: argparse.Namespace, inputs=()) -> None:
    """Refuse, before anything is computed, a ``--json`` or ``--plot`` path that cannot be
    written or would overwrite one of ``inputs`` (:func:`qzs_drake.output_paths.probe_output_file`:
    an :class:`~qzs_drake.errors.InputError` naming the flag); ``--json -`` is stdout."""
    if args.json and args.json != "-":
        probe_output_file(args.json, "--json", inputs=list(inputs))
    if getattr(args, "plot", None):
        probe_output_file(args.plot, "--plot", plot=True, inputs=list(inputs))
def _tqdm():
    try:
        from tqdm import tqdm
    except ImportError:  # optional (the "progress" extra): no bar, no error
        return None
    return tqdm


def _stderr_is_terminal() -> bool:
    try:
        return bool(sys.stderr.isatty())
    except (AttributeError, ValueError, OSError):
        return False


def show_progress_bar(args) -> bool:
    """A bar is shown when tqdm is installed, ``-q``/``--quiet`` is off, and ``--progress`` was
    given or stderr is a terminal."""
    if getattr(args, "quiet", False):
        return False
    if not (getattr(args, "progress", False) or _stderr_is_terminal()):
        return False
    return _tqdm() is not None


class ProgressBar:
    """A tqdm bar on stderr (rate and ETA), fed by the library's progress callbacks.

    Call it as ``bar(done, total, text)`` (``total`` None: unknown, no ETA); ``write(line)``
    prints a line above the bar.  A context manager: the bar is closed on the way out.  The
    bar itself appears at the first call.
    """

    def __init__(self, unit: str = "step", desc: str | None = None):
        self.unit, self.desc, self.bar = unit, desc, None

    def __call__(self, done: int, total: int | None = None, text: str = "") -> None:
        if self.bar is None:
            self.bar = _tqdm()(total=total, unit=self.unit, desc=self.desc, file=sys.stderr, dynamic_ncols=True)
        elif total is not None and self.bar.total != total:
            self.bar.total = total
        self.bar.update(done - self.bar.n)
        if text:
            self.bar.set_postfix_str(text, refresh=False)
        self.bar.refresh()

    def write(self, line: str) -> None:
        if self.bar is None:
            print(line, file=sys.stderr, flush=True)
        else:
            self.bar.write(line, file=sys.stderr)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
            self.bar = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False


def progress_bar(args, unit: str = "step", desc: str | None = None) -> ProgressBar | None:
    """A :class:`ProgressBar` if one is to be shown (:func:`show_progress_bar`), else None
    (the command keeps its own progress lines, or is silent with ``-q``)."""
    return ProgressBar(unit, desc) if show_progress_bar(args) else None


def finite_float(low: float | None = None, high: float | None = None, *, low_inclusive: bool = False,
                 high_inclusive: bool = True):
    """An argparse ``type``: a finite float within (low, high] (inclusiveness as given).

    ``nan``, ``inf`` and out-of-range values are refused at parse time; argparse names the
    flag (``argument --max-step-s: must be a finite number ..., got 'inf'``), exit 2.
    """

    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
        bound = _bound_text(low, high, low_inclusive, high_inclusive)
        if not math.isfinite(value):
            raise argparse.ArgumentTypeError(f"must be a finite number{bound}, got {text!r}")
        if low is not None and (value < low if low_inclusive else value <= low):
            raise argparse.ArgumentTypeError(f"must be a finite number{bound}, got {text!r}")
        if high is not None and (value > high if high_inclusive else value >= high):
            raise argparse.ArgumentTypeError(f"must be a finite number{bound}, got {text!r}")
        return value

    parse.__name__ = "finite number"
    return parse


def positive_int(low: int = 1):
    """An argparse ``type``: an integer >= ``low``."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
        if value < low:
            raise argparse.ArgumentTypeError(f"must be an integer >= {low}, got {text!r}")
        return value

    parse.__name__ = "integer"
    return parse


def _bound_text(low, high, low_inclusive, high_inclusive) -> str:
    parts = []
    if low is not None:
        parts.append(f"{'>=' if low_inclusive else '>'} {low:g}")
    if high is not None:
        parts.append(f"{'<=' if high_inclusive else '<'} {high:g}")
    return (" " + " and ".join(parts)) if parts else ""


def quiet_worker() -> None:
    """Pool initializer: a worker ignores Ctrl-C (the parent handles it and stops the pool)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _install_interrupt_handler():
    main_pid = os.getpid()

    def handler(signum, frame):
        if os.getpid() != main_pid:  # a forked worker: leave without a traceback
            os._exit(EXIT_INTERRUPTED)
        raise KeyboardInterrupt

    try:
        return signal.signal(signal.SIGINT, handler)
    except ValueError:  # not the main thread (e.g. called from a thread in a test)
        return None


def run_command(main_fn, argv=None, *, prog: str) -> int:
    """Run ``main_fn(argv)`` under the error policy above; returns the exit status.

    ``main_fn`` returns 0 (or None) on success and raises :class:`~qzs_drake.errors.InputError`
    or :class:`~qzs_drake.errors.ComputationError` otherwise.  ``argv``: the arguments
    (default ``sys.argv[1:]``); ``--debug`` among them turns tracebacks on.
    """
    argv = list(sys.argv[1:] if argv is None else argv)
    debug = DEBUG_FLAG in argv
    previous = _install_interrupt_handler()
    handler = _log_handler(argv)
    try:
        with warnings.catch_warnings():
            if not debug:  # numpy overflow noise from a diverging model: the error says what happened
                warnings.simplefilter("ignore", RuntimeWarning)
            rc = main_fn(argv)
        return 0 if rc is None else int(rc)
    except SystemExit as exc:  # argparse usage errors (2) and --help (0)
        code = exc.code
        return code if isinstance(code, int) else (0 if code is None else EXIT_INPUT)
    except BrokenPipeError:  # the reader went away (e.g. "| head"): nothing more to say
        try:
            sys.stdout = open(os.devnull, "w")
        except OSError:
            pass
        return 0
    except KeyboardInterrupt:
        if debug:
            traceback.print_exc()
        _say(f"{prog}: interrupted")
        return EXIT_INTERRUPTED
    except QzsError as exc:
        if debug:
            traceback.print_exc()
        _say(f"{prog}: error: {exc}")
        return exc.exit_code
    except Exception as exc:  # a bug: still no traceback unless asked
        if debug:
            traceback.print_exc()
        _say(f"{prog}: internal error: {type(exc).__name__}: {exc} (run with {DEBUG_FLAG} for the traceback)")
        return EXIT_COMPUTATION
    finally:
        if handler is not None:
            logging.getLogger("qzs_drake").removeHandler(handler)
        if previous is not None:
            try:
                signal.signal(signal.SIGINT, previous)
            except ValueError:
                pass


def _log_handler(argv):
    """-v / --verbose (info) or -vv (debug): the qzs_drake logger to stderr; silent otherwise."""
    level = sum(2 if a == "-vv" else 1 for a in argv if a in ("-v", "--verbose", "-vv"))
    if not level:
        return None
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(logging.Formatter("%(name)s: %(message)s"))
    logger = logging.getLogger("qzs_drake")
    logger.addHandler(handler)
    logger.setLevel(logging.DEBUG if level > 1 else logging.INFO)
    return handler


def _say(line: str) -> None:
    try:
        sys.stdout.flush()
    except (OSError, ValueError):
        pass
    print(line, file=sys.stderr, flush=True)
