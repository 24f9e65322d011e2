"""The project's exceptions, in the bottom layer so that every layer can raise them.

Every error that ``qzs_drake`` raises on purpose derives from :class:`QzsError`.  Each class
carries the exit code that the command-line programs use for it:

==========================  ====  ==========================================================
class                       exit  meaning
==========================  ====  ==========================================================
:class:`InputError`         2     bad input or a bad output path; the message names the culprit
                                  (file, line, key, flag or bound)
:class:`ComputationError`   3     a computation failed; the message says what, where, when
                                  (simulation time) and in what state
==========================  ====  ==========================================================

Exit 0 is success and 130 an interrupt (Ctrl-C); no other codes are used on purpose.
"""

from __future__ import annotations

EXIT_OK = 0
EXIT_INPUT = 2
EXIT_COMPUTATION = 3
EXIT_INTERRUPTED = 130


class QzsError(Exception):
    """Base class of every error raised on purpose by ``qzs_drake``."""

    exit_code = EXIT_COMPUTATION


class InputError(QzsError, ValueError):
    """Bad input (a file, a key, a flag, a value out of its bound) or an unusable output path."""

    exit_code = EXIT_INPUT


class ComputationError(QzsError, RuntimeError):
    """A computation that could not finish: the message says what, where, when and in what state."""

    exit_code = EXIT_COMPUTATION
