"""The outputs of any rig model: its static equilibrium and its linearisation there.

statics (``RigModel.static_equilibrium``, :mod:`qzs_drake.params.statics`: every element at
rest, friction and hysteresis relaxed), named by the model's own bodies and elements:

* ``has_static_equilibrium``: False when a support cannot carry its load (then the others are
  empty, and so are the linear and frequency-response outputs);
* ``<body>_position_mm``: each body's position, from the rig's reference configuration
  (upward; the unloaded rig for a disk stack, the static equilibrium for a quarter car
  written that way);
* ``<element>_deflection_mm`` and ``<element>_force_n``: each elastic element's compression
  D = x_bottom - x_top and force at rest (springs, contacts, hysteresis); an element's own
  offset is in its law (a quarter car written from its static equilibrium has D = 0 and the
  static loads as forces);
* ``<element>_stiffness_n_per_mm``: each spring's and contact's tangent stiffness at rest,
  dF/dD of its rest force by a central difference (the statics' own step, 1e-9 max(1, |D|) m).

linear (``qzs_drake.analyses.linearization.linearize``, Drake ``Linearize`` about the static
equilibrium; empty when there is none):

* a one-body model, the isolator's columns (:data:`ONE_BODY_LINEAR_COLUMNS`, as seed 000's
  rig by ``linearize_disk_stack``): ``natural_frequency_hz`` and ``damping_ratio`` of its
  lowest mode (the modes of A: f = |lambda| / (2 pi), zeta = -Re(lambda) / |lambda|),
  ``undamped_natural_frequency_hz`` sqrt(k / m) / (2 pi) and the tangent stiffness k
  (``tangent_stiffness_n_per_mm``) of the body on everything that holds it;
* a model of N bodies, ``f<i>_hz`` and ``zeta<i>`` of its modes, i = 1 .. N by ascending
  frequency (a hysteretic state's neutral zero eigenvalue is not a mode:
  ``modes_from_state_matrix(drop_zero=True)``).
"""

from __future__ import annotations

import numpy as np

from qzs_drake.analyses.linearization import linearize
from qzs_drake.analyses.study.features import NO_EQUILIBRIUM_ERRORS, no_equilibrium
from qzs_drake.params.statics import ELASTIC_ROLES

STIFF_ROLES = ("spring", "contact")


def statics_layout(model) -> dict:
    """The names the generic statics columns are made of (JSON-able, kept in the options)."""
    return {"bodies": list(model.body_names),
            "elastic": [e.name for e in model.elements if e.ROLE in ELASTIC_ROLES],
            "stiff": [e.name for e in model.elements if e.ROLE in STIFF_ROLES]}


def statics_columns(layout) -> list:
    return (["has_static_equilibrium"] + [f"{b}_position_mm" for b in layout["bodies"]]
            + [f"{e}_{q}" for e in layout["elastic"] for q in ("deflection_mm", "force_n")]
            + [f"{e}_stiffness_n_per_mm" for e in layout["stiff"]])


def _rest_stiffness(element, D) -> float:
    h = 1e-9 * max(1.0, abs(D))
    f = element.rest_force(np.array([D - h, D + h]))
    return float(f[1] - f[0]) / (2.0 * h)


def statics(model, layout) -> dict:
    """The generic statics columns of ``model`` (see the module docstring)."""
    out = dict.fromkeys(statics_columns(layout))
    try:
        state = model.static_equilibrium()
    except NO_EQUILIBRIUM_ERRORS:  # a support cannot carry its load
        out["has_static_equilibrium"] = False
        return out
    out["has_static_equilibrium"] = True
    for b in layout["bodies"]:
        out[f"{b}_position_mm"] = state.position_of(model, b) * 1e3
    for name in layout["elastic"]:
        out[f"{name}_deflection_mm"] = state.deflections_m[name] * 1e3
        out[f"{name}_force_n"] = state.forces_n[name]
    for name in layout["stiff"]:
        out[f"{name}_stiffness_n_per_mm"] = _rest_stiffness(model.element(name), state.deflections_m[name]) * 1e-3
    return out


ONE_BODY_LINEAR_COLUMNS = ("natural_frequency_hz", "damping_ratio", "undamped_natural_frequency_hz",
                           "tangent_stiffness_n_per_mm")


def linear_columns(n_bodies: int) -> list:
    if n_bodies == 1:
        return list(ONE_BODY_LINEAR_COLUMNS)
    return [f"f{i}_hz" for i in range(1, n_bodies + 1)] + [f"zeta{i}" for i in range(1, n_bodies + 1)]


def one_body_linear(report) -> dict:
    """The :data:`ONE_BODY_LINEAR_COLUMNS` of a one-body model's ``LinearizationReport``."""
    mode = report.modes[0] if report.modes else {"frequency_hz": None, "damping_ratio": None}
    return {"natural_frequency_hz": mode["frequency_hz"], "damping_ratio": mode["damping_ratio"],
            "undamped_natural_frequency_hz": report.undamped_natural_frequency_hz,
            "tangent_stiffness_n_per_mm": report.tangent_stiffness_n_per_mm}


def linear(model, options) -> dict:
    """The linear columns of ``model`` by ``linearize`` (see the module docstring)."""
    n = model.n_bodies
    out = dict.fromkeys(linear_columns(n))
    try:
        rep = linearize(model)
    except NO_EQUILIBRIUM_ERRORS:
        if no_equilibrium(model) is None:
            raise
        return out  # no operating point (statics says so)
    if n == 1:
        return one_body_linear(rep)
    for i, mode in enumerate(rep.modes[:n], 1):
        out[f"f{i}_hz"], out[f"zeta{i}"] = mode["frequency_hz"], mode["damping_ratio"]
    return out
