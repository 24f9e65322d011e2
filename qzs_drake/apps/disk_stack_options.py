"""The disk-stack model flags shared by ``linearize`` and ``sweep`` (defined once).

``add_model_flags(parser)`` adds ``--mass-kg``, ``--c-n-s-per-mm``, ``--mu`` (each a finite
number, checked at the flag) and ``--equilibrium``; ``load_model(args)`` loads the
parameter set with those overrides and returns ``(params, equilibrium)`` where the
equilibrium choice has been checked against the stable equilibria the stack actually has
under that mass.  Every refusal is an :class:`~qzs_drake.errors.InputError` naming the
flag, the parameter file and the mass.
"""

from __future__ import annotations

from qzs_drake.apps.cli import finite_float
from qzs_drake.params.disk_stack_params import load_disk_stack_parameters
from qzs_drake.params.loading import ParameterError, resolve_parameter_file
from qzs_drake.physics.disk_stack import NoEquilibriumError

SCHEMA = "qzs-disk-stack/1"


def add_model_flags(parser, group_title: str | None = "model"):
    """Add the model override flags to ``parser`` (in a group titled ``group_title``)."""
    g = parser.add_argument_group(group_title) if group_title else parser
    g.add_argument("--mass-kg", type=finite_float(low=0.0, high=1e5),
                   help="suspended mass in kg (default: the parameter file's)")
    g.add_argument("--c-n-s-per-mm", type=finite_float(low=0.0, high=1e3, low_inclusive=True),
                   help="viscous damping c in N s/mm; replaces the file's")
    g.add_argument("--mu", type=finite_float(low=0.0, high=10.0, low_inclusive=True),
                   help="Coulomb friction coefficient (force mu m g, seed 000); replaces the file's")
    g.add_argument("--equilibrium", default="lowest",
                   help="static equilibrium to start from when there are several: lowest, highest "
                        "or an index 0, 1, ... (default lowest)")
    return parser


def parse_equilibrium_choice(text: str, flag: str = "--equilibrium"):
    """'lowest' / 'highest' / an integer index; refuses anything else naming ``flag``."""
    if text in ("lowest", "highest"):
        return text
    try:
        return int(text)
    except (TypeError, ValueError):
        raise ParameterError(f"{flag}: lowest, highest or an integer index, got {text!r}") from None


def load_model(args, parameters: str):
    """``(params, equilibrium)`` for parsed ``args`` and the ``parameters`` name or path."""
    choice = parse_equilibrium_choice(args.equilibrium)
    params = load_disk_stack_parameters(
        parameters, mass_kg=args.mass_kg,
        c_n_s_per_m=None if args.c_n_s_per_mm is None else args.c_n_s_per_mm * 1e3, mu=args.mu)
    source = resolve_parameter_file(parameters, SCHEMA)
    mass_text = (f"--mass-kg {args.mass_kg:g}" if args.mass_kg is not None
                 else f"mass_kg {params.mass_kg:g} (from the file)")
    load = params.mass_kg * params.gravity_m_s2
    try:
        stable = params.stack.stable_equilibria_for_load(load)
    except NoEquilibriumError as exc:
        raise ParameterError(f"{source}: {mass_text}: the stack cannot carry {params.mass_kg:g} kg "
                             f"({load:.6g} N): {exc}") from None
    if isinstance(choice, int) and not -len(stable) <= choice < len(stable):
        raise ParameterError(f"--equilibrium {choice}: {source} with {mass_text} has {len(stable)} stable "
                             f"equilibri{'um' if len(stable) == 1 else 'a'} (index 0..{len(stable) - 1}, "
                             f"or lowest / highest)")
    return params, choice
