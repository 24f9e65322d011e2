"""The model flags shared by ``linearize`` and ``sweep`` (defined once).

``add_model_flags(parser)`` adds ``--mass-kg``, ``--c-n-s-per-mm``, ``--mu`` (each a finite
number, checked at the flag) and ``--equilibrium``; ``load_model(args, name_or_path)`` loads
any model file (``qzs_drake.params.model_file.load_model``: a shipped name or a file of any
schema -- ``qzs-model/1``, ``qzs-disk-stack/1``, ``qzs-quarter-car/1``,
``qzs-calibrated-model/1``) with those overrides, every element of it kept, and returns
``(model, equilibrium)`` where the equilibrium choice has been checked against the stable
static equilibria the model actually has under that mass.  Every refusal is an
:class:`~qzs_drake.errors.InputError` naming the flag, the model file and the mass.
"""

from __future__ import annotations

from qzs_drake.apps.cli import finite_float
from qzs_drake.params.loading import ParameterError
from qzs_drake.params.model_file import load_model as load_model_file
from qzs_drake.params.model_file import resolve_model_file
from qzs_drake.physics.disk_stack import NoEquilibriumError
from qzs_drake.physics.oblique_spring import NoEquilibriumError as MechanismNoEquilibriumError


def add_model_flags(parser, group_title: str | None = "model"):
    """Add the model override flags to ``parser`` (in a group titled ``group_title``)."""
    g = parser.add_argument_group(group_title) if group_title else parser
    g.add_argument("--mass-kg", type=finite_float(low=0.0, high=1e5),
                   help="suspended mass in kg (the output body's; default: the model file's)")
    g.add_argument("--c-n-s-per-mm", type=finite_float(low=0.0, high=1e3, low_inclusive=True),
                   help="viscous damping c in N s/mm between the suspended mass and the excitation; replaces the "
                        "file's")
    g.add_argument("--mu", type=finite_float(low=0.0, high=10.0, low_inclusive=True),
                   help="Coulomb friction coefficient (force mu m g, seed 000) between the suspended mass and the "
                        "excitation; replaces the file's")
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
    """``(model, equilibrium)`` for parsed ``args`` and the ``parameters`` name or path (a
    :class:`~qzs_drake.params.model.RigModel` with the flags' overrides)."""
    choice = parse_equilibrium_choice(args.equilibrium)
    model = load_model_file(parameters, mass_kg=args.mass_kg,
                            c_n_s_per_m=None if args.c_n_s_per_mm is None else args.c_n_s_per_mm * 1e3, mu=args.mu)
    source = resolve_model_file(parameters)
    mass_text = (f"--mass-kg {args.mass_kg:g}" if args.mass_kg is not None
                 else f"mass_kg {model.mass_kg:g} (from the file)")
    try:
        model.static_equilibrium(0.0, choice)
    except (NoEquilibriumError, MechanismNoEquilibriumError) as exc:
        what = "the stack" if model.elements_of_type("disk_stack") else f"{model.name!r}"
        raise ParameterError(f"{source}: {mass_text}: {what} cannot carry {model.mass_kg:g} kg "
                             f"({model.mass_kg * model.gravity_m_s2:.6g} N): {exc}") from None
    except ParameterError as exc:
        if isinstance(choice, int):
            raise ParameterError(f"--equilibrium {choice}: {source} with {mass_text}: {exc}") from None
        raise
    return model, choice
