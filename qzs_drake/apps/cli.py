"""One runner and one error policy for every ``python -m qzs_drake.<command>`` program.

Exit status (the same for every command; classes in :mod:`qzs_drake.errors`):

====  =====================================================================================
0     done
2     bad input or a bad output path (:class:`~qzs_drake.errors.InputError`, and argparse's
      own usage errors); the message names the culprit: file, line, key, flag or bound
3     the computation failed (:class:`~qzs_drake.errors.ComputationError`): what, where,
      the simulation time and the state; also any unexpected error (a bug), reported as
      "internal error" with its type
130   interrupted (Ctrl-C, SIGINT): one line ``<prog>: interrupted``; whatever the command had
      finished and promised to keep (e.g. the sweep's finished rows) is written first
143   terminated (SIGTERM, ``kill PID``; 128 + 15, as a shell reports it): handled as Ctrl-C is,
      one line ``<prog>: terminated``
====  =====================================================================================

On 130 and 143 the command's worker processes are ended (not drained), no output file is
left half-written and no temporary is left; a second signal while it stops ends it at once.
Warnings (``warnings.warn`` in the library) print once each as ``<prog>: warning: <text>``
on stderr, also with ``-q``.

``-q`` / ``--quiet`` means one thing for every command: nothing on stdout or stderr but errors
and warnings, and the document asked for with ``--json -`` (:func:`add_output_flags`,
:func:`add_common_flags`; a command whose own code prints runs its body in :func:`quiet_output`).
Long runs show a tqdm progress bar with an ETA on stderr when stderr is a terminal or with
``--progress`` (:func:`progress_bar`; ``-q`` turns it off; without tqdm installed, no bar);
:func:`progress_reporter` gives the bar, or whole progress lines (:class:`ProgressLines`) for a
log or a pipe, or nothing with ``-q``.
``-v`` / ``-vv`` send the library's ``qzs_drake`` logger to stderr (info / debug); the
library itself never prints and is silent by default.  No traceback is printed unless
``--debug`` is on the command line (numpy's RuntimeWarnings,
e.g. overflow in a diverging simulation, are shown only with ``--debug`` too).

API (small on purpose; new commands use exactly this)::

    from qzs_drake.apps.cli import add_common_flags, finite_float, run_command

    def build_parser():
        p = argparse.ArgumentParser(prog="python -m qzs_drake.mycmd")
        p.add_argument("--mass-kg", type=finite_float(low=0.0))   # refuses nan/inf/<=0, names the flag
        add_common_flags(p, progress=True)                         # --debug, -v, -q, --version (--progress)
        return p

    def _main(argv):                 # parse, compute, write; raise InputError / ComputationError
        args = build_parser().parse_args(argv)
        ...
        return 0

    def main(argv=None) -> int:
        return run_command(_main, argv, prog="python -m qzs_drake.mycmd")

``run_command`` also makes Ctrl-C and SIGTERM quiet in worker processes (a forked worker
inherits a handler that exits it silently; give pools ``initializer=quiet_worker`` and stop
them with :func:`qzs_drake.analyses.worker_pools.stop_pool` when they are left by an exception).
"""

from __future__ import annotations

import argparse
import contextlib
import logging
import math
import multiprocessing
import os
import signal
import sys
import time
import traceback
import warnings

from qzs_drake import __version__
from qzs_drake.analyses.worker_pools import quiet_worker  # noqa: F401  (re-exported: the pools' initializer)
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


QUIET_HELP = ("quiet: nothing on stdout or stderr but errors and warnings (and the document asked for with "
              "--json -)")


def add_quiet_flag(parser) -> None:
    """``-q`` / ``--quiet`` (:data:`QUIET_HELP`), unless the parser has it already."""
    if "-q" not in getattr(parser, "_option_string_actions", {}):
        parser.add_argument("-q", "--quiet", action="store_true", help=QUIET_HELP)


def add_common_flags(parser: argparse.ArgumentParser, *, progress: bool = False) -> argparse.ArgumentParser:
    """Add the flags every command shares (``--debug``: show tracebacks; ``-v``; ``--version``;
    ``-q`` when the command has not added it with :func:`add_output_flags`) and, with
    ``progress=True`` (commands with long runs), ``--progress``: a progress bar even when stderr
    is not a terminal; returns ``parser``."""
    add_quiet_flag(parser)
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
                     quiet_help: str | None = None):
    """The "output" group of a command that writes one document and maybe one figure.

    ``--json OUT.json`` (a PATH is required, ``'-'``: stdout), ``--plot OUT.png`` (when
    ``plot_what`` is given; the suffix picks the format) and ``-q`` / ``--quiet`` (the same for
    every command: nothing on stdout or stderr but errors and warnings, and the document of
    ``--json -``).  Check them before computing with :func:`probe_output_flags`.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The command's parser.
    json_what : str
        What the JSON holds, for the help ("the rows": "write the rows as JSON ('-': stdout)").
    plot_what : str, optional
        What the plot draws, for the help; None: no ``--plot`` flag.
    quiet_help : str, optional
        What ``--quiet`` silences in this command, appended to :data:`QUIET_HELP`.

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
    g.add_argument("-q", "--quiet", action="store_true",
                   help=QUIET_HELP + (f"; here: {quiet_help}" if quiet_help else ""))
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


class ProgressLines:
    """Progress as whole lines on stderr, for logs and pipes (no bar): ``bar(done, total, text)``
    prints ``"<desc>: [done/total] text (rate <unit>/s, ETA s)"``, newline-terminated, at the first
    call, at the last (done == total) and at most every ``interval_s`` in between; ``write(line)``
    prints a line.  The same calls as :class:`ProgressBar` (a context manager too)."""

    def __init__(self, unit: str = "step", desc: str | None = None, interval_s: float = 2.0, stream=None):
        self.unit, self.desc, self.interval_s = unit, desc, interval_s
        self.stream = stream
        self.t0 = self.last = None

    def __call__(self, done: int, total: int | None = None, text: str = "") -> None:
        now = time.perf_counter()
        if self.t0 is None:
            self.t0 = now
        final = total is not None and done >= total
        if self.last is not None and not final and now - self.last < self.interval_s:
            return
        self.last = now
        rate = done / (now - self.t0) if now > self.t0 else None
        count = f"[{done}/{total}]" if total is not None else f"[{done}]"
        timing = []
        if rate:
            timing.append(f"{rate:.3g} {self.unit}/s")
            if total is not None and not final:
                timing.append(f"ETA {(total - done) / rate:.0f} s")
        line = " ".join(x for x in (f"{self.desc}:" if self.desc else "", count, text,
                                    f"({', '.join(timing)})" if timing else "") if x)
        self.write(line)

    def write(self, line: str) -> None:
        stream = self.stream or sys.stderr
        stream.write(line.rstrip("\n") + "\n")
        stream.flush()

    def close(self) -> None:
        pass

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False


def progress_reporter(args, unit: str = "step", desc: str | None = None):
    """What a command reports its progress through: a :class:`ProgressBar` when one is to be shown
    (:func:`show_progress_bar`), None with ``-q``, else :class:`ProgressLines` (one newline-terminated
    line per update, at most every 2 s: logs and pipes never get lines run together)."""
    if getattr(args, "quiet", False):
        return None
    return ProgressBar(unit, desc) if show_progress_bar(args) else ProgressLines(unit, desc)


class _KeepLines:
    """A text stream that passes on only the whole lines ``keep(line)`` accepts (the rest dropped)."""

    def __init__(self, stream, keep):
        self.stream, self.keep, self.pending = stream, keep, ""

    def write(self, text: str) -> int:
        self.pending += text
        *lines, self.pending = self.pending.split("\n")
        for line in lines:
            if self.keep(line):
                self.stream.write(line + "\n")
        return len(text)

    def flush(self) -> None:
        self.stream.flush()

    def finish(self) -> None:
        if self.pending and self.keep(self.pending):
            self.stream.write(self.pending)
        self.pending = ""
        self.flush()

    def isatty(self) -> bool:
        return False

    def __getattr__(self, name):
        return getattr(self.stream, name)


def _is_error_or_warning(line: str) -> bool:
    low = line.lower()
    return "error" in low or "warning" in low or "interrupted" in low


@contextlib.contextmanager
def quiet_output(args):
    """With ``-q`` (``args.quiet``): inside the block nothing reaches stdout (but the document of
    ``--json -``) and only the lines of stderr that are errors, warnings or the interruption notice
    (``prog: error: ...``, ``prog: warning: ...``); without ``-q`` it does nothing.  For a command whose
    own code prints: ``with quiet_output(args): return body(args)``."""
    if not getattr(args, "quiet", False):
        yield
        return
    out, err = sys.stdout, sys.stderr
    new_out = None if getattr(args, "json", None) == "-" else _KeepLines(out, lambda line: False)
    new_err = _KeepLines(err, _is_error_or_warning)
    if new_out is not None:
        sys.stdout = new_out
    sys.stderr = new_err
    try:
        yield
    finally:
        for stream in (new_out, new_err):
            if stream is not None:
                try:
                    stream.finish()
                except (OSError, ValueError):
                    pass
        sys.stdout, sys.stderr = out, err


def info(args, line: str) -> None:
    """A line for the user on stderr (what was written, how long it took), unless ``-q``."""
    if not getattr(args, "quiet", False):
        print(line, file=sys.stderr, flush=True)


def warn(prog: str, text: str) -> None:
    """``<prog>: warning: <text>`` on stderr (shown with ``-q`` too)."""
    print(f"{prog}: warning: {text}", file=sys.stderr, flush=True)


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


EXIT_TERMINATED = 143  # 128 + SIGTERM (15), as a shell reports a process ended by SIGTERM


class Terminated(KeyboardInterrupt):
    """Raised in the main process by SIGTERM (``kill PID``), so that a command stops as it does
    on Ctrl-C: every ``except KeyboardInterrupt`` and ``finally`` runs (pools stopped, finished
    work kept, temporaries removed); :func:`run_command` exits 143."""


class _Signals:
    """The handlers of SIGINT and SIGTERM while a command runs (the main process only).

    The first signal raises KeyboardInterrupt (SIGINT) or :class:`Terminated` (SIGTERM) in the
    main thread; a second one while the command stops ends its worker processes and the
    process at once (``os._exit``: the user asked twice).  A forked worker that inherited the
    handler leaves silently with the signal's exit code."""

    def __init__(self, prog: str):
        self.prog, self.main_pid, self.received, self.previous = prog, os.getpid(), None, {}

    def install(self) -> None:
        for signum in (signal.SIGINT, signal.SIGTERM):
            try:
                self.previous[signum] = signal.signal(signum, self.handle)
            except ValueError:  # not the main thread (e.g. called from a thread in a test)
                return

    def restore(self) -> None:
        for signum, previous in self.previous.items():
            try:
                signal.signal(signum, previous if previous is not None else signal.SIG_DFL)
            except (ValueError, TypeError):
                pass
        self.previous = {}

    @staticmethod
    def exit_code(signum) -> int:
        return EXIT_TERMINATED if signum == signal.SIGTERM else EXIT_INTERRUPTED

    def handle(self, signum, frame):
        if os.getpid() != self.main_pid:  # a forked worker: leave without a traceback
            os._exit(self.exit_code(signum))
        if self.received is not None:  # a second signal while stopping: stop now
            _end_children(set(), grace_s=0.5)
            _say(f"{self.prog}: {'terminated' if signum == signal.SIGTERM else 'interrupted'} again: stopped at once")
            os._exit(self.exit_code(signum))
        self.received = signum
        raise Terminated() if signum == signal.SIGTERM else KeyboardInterrupt()


def _end_children(keep, grace_s: float = 2.0) -> None:
    """End the multiprocessing children of this process not in ``keep`` (a safety net behind the
    pools' own :func:`~qzs_drake.analyses.worker_pools.stop_pool`): SIGTERM, SIGKILL after ``grace_s``."""
    children = [p for p in multiprocessing.active_children() if p not in keep]
    for p in children:
        p.terminate()
    for p in children:
        p.join(grace_s)
        if p.is_alive():
            p.kill()
            p.join(1.0)


class _WarningPrinter:
    """``warnings.showwarning`` for a command: ``<prog>: warning: <text>`` on stderr, each text
    once, at most :attr:`PER_PLACE` different texts from one place in the code (a warning raised
    in a loop with a number in it); :meth:`finish` then counts the rest in one line.  With
    ``--debug``: every text, with its category and where it was raised."""

    PER_PLACE = 3

    def __init__(self, prog: str, debug: bool):
        self.prog, self.debug, self.shown, self.per_place, self.held = prog, debug, set(), {}, {}

    def __call__(self, message, category, filename, lineno, file=None, line=None):
        text = str(message)
        if text in self.shown:
            return
        self.shown.add(text)
        place = (category.__name__, filename, lineno)
        self.per_place[place] = self.per_place.get(place, 0) + 1
        if self.per_place[place] > self.PER_PLACE and not self.debug:
            self.held[place] = self.held.get(place, 0) + 1
            return
        where = f" ({category.__name__} at {filename}:{lineno})" if self.debug else ""
        _say(f"{self.prog}: warning: {text}{where}")

    def finish(self) -> None:
        for (category, filename, lineno), n in self.held.items():
            _say(f"{self.prog}: warning: and {n} more {category} like the last from {os.path.basename(filename)}:"
                 f"{lineno} (--debug shows them)")
        self.held = {}


def run_command(main_fn, argv=None, *, prog: str) -> int:
    """Run ``main_fn(argv)`` under the error policy above; returns the exit status.

    ``main_fn`` returns 0 (or None) on success and raises :class:`~qzs_drake.errors.InputError`
    or :class:`~qzs_drake.errors.ComputationError` otherwise.  ``argv``: the arguments
    (default ``sys.argv[1:]``); ``--debug`` among them turns tracebacks on.  A note added to
    the KeyboardInterrupt (``exc.add_note("rerun to resume")``) ends the line of 130 / 143.
    """
    argv = list(sys.argv[1:] if argv is None else argv)
    debug = DEBUG_FLAG in argv
    signals = _Signals(prog)
    children = set(multiprocessing.active_children())
    signals.install()
    handler = _log_handler(argv)
    printer = _WarningPrinter(prog, debug)
    try:
        with warnings.catch_warnings():
            if not debug:  # numpy overflow noise from a diverging model: the error says what happened
                warnings.simplefilter("ignore", RuntimeWarning)
            warnings.showwarning = printer
            try:
                rc = main_fn(argv)
            finally:
                printer.finish()
        rc = 0 if rc is None else int(rc)
        if rc == EXIT_INTERRUPTED and signals.received == signal.SIGTERM:
            return EXIT_TERMINATED
        return rc
    except SystemExit as exc:  # argparse usage errors (2) and --help (0)
        code = exc.code
        return code if isinstance(code, int) else (0 if code is None else EXIT_INPUT)
    except BrokenPipeError:  # the reader went away (e.g. "| head"): nothing more to say
        try:
            sys.stdout = open(os.devnull, "w")
        except OSError:
            pass
        return 0
    except KeyboardInterrupt as exc:
        if debug:
            traceback.print_exc()
        _end_children(children)
        terminated = isinstance(exc, Terminated) or signals.received == signal.SIGTERM
        notes = "".join(f"; {n}" for n in getattr(exc, "__notes__", ()))
        _say(f"{prog}: {'terminated' if terminated else 'interrupted'}{notes}")
        return EXIT_TERMINATED if terminated else EXIT_INTERRUPTED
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
        signals.restore()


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
