"""``qzs COMMAND [ARGS...]``: every qzs_drake command behind one console script.

``qzs sweep seed-000 --freqs-hz 4:26:2`` is ``python -m qzs_drake.sweep seed-000 --freqs-hz 4:26:2``;
the same exit codes and flags (``qzs_drake.apps.cli``).  A new command registers itself by
adding its module to :data:`COMMANDS` (the module has ``main(argv) -> int``).
"""

from __future__ import annotations

import importlib
import os
import sys

from qzs_drake import __version__

COMMANDS = {
    "linearize": ("qzs_drake.apps.linearize", "static equilibrium, Drake Linearize, modes (disk stack)"),
    "sweep": ("qzs_drake.apps.sweep", "stepped-sine transmissibility sweep (disk stack)"),
    "compare": ("qzs_drake.apps.compare", "quarter-car comparison: modes, sweeps, roads, bump, comfort"),
    "calibrate": ("qzs_drake.apps.calibrate", "calibrate a model against a qzs-measurement/1 folder"),
    "frf": ("qzs_drake.apps.frf", "nonlinear frequency response by harmonic balance: branches, stability"),
    "study": ("qzs_drake.apps.study", "design study / Monte Carlo over a model (local pool or Dask)"),
    "synthesize": ("qzs_drake.apps.synthesize", "write a synthetic qzs-measurement/1 folder from a model"),
}


def usage() -> str:
    width = max(map(len, COMMANDS))
    lines = ["usage: qzs COMMAND [ARGS...]   (qzs COMMAND --help for its flags)", "", "commands:"]
    lines += [f"  {name:<{width}}  {text}" for name, (_, text) in COMMANDS.items()]
    lines += ["", "example: qzs linearize seed-000 --mass-kg 10.7 --json -",
              "exit status: 0 done, 2 bad input or output path, 3 computation failed, 130 interrupted"]
    return "\n".join(lines)


def _say(text: str) -> None:
    """Print to stdout; a reader that went away (``qzs --help | head``) ends it quietly."""
    try:
        print(text)
        sys.stdout.flush()
    except BrokenPipeError:
        sys.stdout = open(os.devnull, "w")


def main(argv=None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] in ("-h", "--help"):
        _say(usage())
        return 0 if argv else 2
    if argv[0] == "--version":
        _say(f"qzs_drake {__version__}")
        return 0
    if argv[0] not in COMMANDS:
        print(f"qzs: error: unknown command {argv[0]!r}; one of {', '.join(COMMANDS)}", file=sys.stderr)
        return 2
    module = importlib.import_module(COMMANDS[argv[0]][0])
    return module.main(argv[1:])


if __name__ == "__main__":
    sys.exit(main())
