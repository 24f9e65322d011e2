"""What a rig model has, as the study's output groups ask it: which groups, and which columns
of them, a :class:`~qzs_drake.params.model.RigModel` gets does not depend on its file's format.

* :func:`quarter_car_reason`: None for a quarter car (two bodies on a ``road`` excitation node,
  read by ``qzs_drake.diagrams.quarter_car.quarter_car_layout``: sprung body on its
  suspension, unsprung body on its tyre), else why not.  A two-mass isolator has the same
  network but a ``base``: it is an isolator, swept from its base, not a car on a road.
* :func:`disk_stack_support`: the one disk stack of a model and the load it carries at rest
  (the weight of the body on top of it and of every body resting on that one), or None --
  the disk-stack columns of ``statics`` (seed 000's figures of a stack) need it.
* :func:`no_equilibrium`: why the model has no static equilibrium (a support that cannot
  carry its load: a disk stack's ``NoEquilibriumError``, an oblique-spring mechanism's
  ``ParameterError`` naming its stroke), or None;
* :func:`is_disk_stack_isolator`: seed 000's rig -- one body on one disk stack to the
  excitation node (``[body, node]``, with any other elements): what ``linearize_disk_stack``
  reports on.
"""

from __future__ import annotations

from qzs_drake.checks import ParameterError
from qzs_drake.diagrams.quarter_car import quarter_car_layout
from qzs_drake.errors import InputError
from qzs_drake.params.statics import ELASTIC_ROLES
from qzs_drake.physics.disk_stack import NoEquilibriumError

#: what the static equilibrium raises when a support cannot carry its load
NO_EQUILIBRIUM_ERRORS = (NoEquilibriumError, ParameterError)

QUARTER_CAR_NODE = "road"


def quarter_car_reason(model) -> str | None:
    """None when ``model`` is a quarter car (see the module docstring), else why it is not."""
    if model.excitation.node != QUARTER_CAR_NODE or model.n_bodies != 2:
        return (f"model {model.name!r} is not a quarter car (two bodies on a {QUARTER_CAR_NODE!r} excitation "
                f"node; it has {model.n_bodies} bod{'y' if model.n_bodies == 1 else 'ies'} on "
                f"{model.excitation.node!r})")
    try:
        quarter_car_layout(model)
    except InputError as exc:
        return str(exc)
    return None


def no_equilibrium(model) -> Exception | None:
    """The error of ``model.static_equilibrium()`` when a support cannot carry its load, else None.
    Called after an analysis failed with one of :data:`NO_EQUILIBRIUM_ERRORS`, to tell "no
    operating point" (the outputs are empty, as statics say) from a failure."""
    try:
        model.static_equilibrium()
    except NO_EQUILIBRIUM_ERRORS as exc:
        return exc
    return None


def _stack(model):
    stacks = model.elements_of_type("disk_stack")
    return stacks[0] if len(stacks) == 1 else None


def supported_weight_n(model, body: str) -> float | None:
    """The weight (N) resting on ``body``'s support: its own and that of every body resting on
    it through elastic elements (statics' convention: a body rests on the elements that have it
    on top); None when a body above rests on more than one node (the share is indeterminate)."""
    g = model.gravity_m_s2
    total, todo, seen = 0.0, [body], set()
    while todo:
        b = todo.pop()
        if b in seen:
            return None  # a loop
        seen.add(b)
        total += model.bodies[model.body_index(b)].mass_kg * g
        for e in model.elements:
            top, bottom = e.between
            if e.ROLE in ELASTIC_ROLES and bottom == b and model.is_body(top):
                below = {x.between[1] for x in model.elements if x.ROLE in ELASTIC_ROLES and x.between[0] == top}
                if len(below) != 1:
                    return None
                todo.append(top)
    return total


def disk_stack_support(model):
    """(the disk-stack element, the load it carries at rest, N) or None: the model has exactly
    one disk stack, with a body on top, no other spring or contact element between the same two
    nodes (a hysteresis element beside it is taken relaxed at rest, as the statics take it), and
    a determinate load (:func:`supported_weight_n`)."""
    stack = _stack(model)
    if stack is None or not model.is_body(stack.between[0]):
        return None
    for e in model.elements_between(*stack.between):
        if e is not stack and e.ROLE in ("spring", "contact"):
            return None
    load = supported_weight_n(model, stack.between[0])
    return None if load is None else (stack, load)


def is_disk_stack_isolator(model) -> bool:
    """Seed 000's rig: one body on one disk stack ``[body, excitation node]`` (any other elements)."""
    stack = _stack(model)
    return (stack is not None and model.n_bodies == 1
            and stack.between == (model.body_names[0], model.excitation.node))
