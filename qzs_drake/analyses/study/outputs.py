"""The output groups of a study, offered by what the design's model has (``features.py``), not by
its file's format: every design is a :class:`~qzs_drake.params.model.RigModel`.

* ``statics``, every model: its static equilibrium, named by its bodies and elements
  (``outputs_rig.statics``: ``has_static_equilibrium``, ``<body>_position_mm``,
  ``<element>_deflection_mm`` / ``_force_n`` / ``_stiffness_n_per_mm``), and in front of them
  the columns of what the model has: a model with one disk stack gets seed 000's figures of
  the stack under its load (``outputs_disk_stack.STATICS_COLUMNS``: ``load_n``,
  ``qzs_load_n``, ``min_stiffness_n_per_mm``, the QZS band, snap-through, ``max_h_over_t``;
  options ``qzs_threshold_n_per_mm``, ``n_points``), a quarter car the wheel rate, strut
  stiffness and QZS band in wheel travel (``outputs_quarter_car.STATICS_COLUMNS``; a quarter
  car's strut is read as a strut, whatever its spring).
* ``linear``, every model: a one-body model gets the isolator's columns
  (``natural_frequency_hz``, ``damping_ratio``, ``undamped_natural_frequency_hz``,
  ``tangent_stiffness_n_per_mm``), seed 000's rig (one body on one disk stack) by
  ``linearize_disk_stack``, any other by the generic ``linearize``; a quarter car by
  ``ride_metrics.linear_modes`` (``f1_hz``, ``f2_hz``, ``zeta1``, ``zeta2``); any other model
  of N bodies by ``linearize`` (``f<i>_hz``, ``zeta<i>``, i = 1 .. N).
* ``frequency_response``, a model with a transmissibility (input and output sensors) or a
  quarter car: ``frequency_response.py``.
* ``ride``, a quarter car: roads and the bump (``outputs_quarter_car.py``).

``register_output_group`` adds a group (its ``offered`` says which models get it).
"""

from __future__ import annotations

from qzs_drake.analyses.study import frequency_response as fr
from qzs_drake.analyses.study import outputs_disk_stack, outputs_quarter_car, outputs_rig
from qzs_drake.analyses.study.features import disk_stack_support, is_disk_stack_isolator, quarter_car_reason
from qzs_drake.analyses.study.groups import OutputGroup, always
from qzs_drake.errors import InputError


# ------------------------------------------------------------------ statics
def _parse_statics(obj, where, path, model) -> dict:
    quarter_car = quarter_car_reason(model) is None
    has_stack = not quarter_car and disk_stack_support(model) is not None
    where.keys(obj, path, optional=("qzs_threshold_n_per_mm", "n_points") if has_stack else ())
    options = outputs_disk_stack.parse_statics_options(obj, where, path) if has_stack else {}
    options["disk_stack"] = has_stack
    options["quarter_car"] = quarter_car
    options["layout"] = outputs_rig.statics_layout(model)
    specific = _statics_specific_columns(options)
    for c in outputs_rig.statics_columns(options["layout"]):
        if c in specific:
            raise where.error(path, f"model {model.name!r}: the statics column {c!r} of one of its bodies or "
                                    f"elements is also one of the {'disk stack' if has_stack else 'quarter car'}'s; "
                                    f"rename that body or element")
    return options


def _statics_specific_columns(options) -> list:
    return ((list(outputs_disk_stack.STATICS_COLUMNS) if options["disk_stack"] else [])
            + (list(outputs_quarter_car.STATICS_COLUMNS) if options["quarter_car"] else []))


def _statics_columns(options) -> list:
    return _statics_specific_columns(options) + outputs_rig.statics_columns(options["layout"])


def _statics(model, options) -> dict:
    out = {}
    if options["disk_stack"]:
        out.update(outputs_disk_stack.statics(model, options))
    if options["quarter_car"]:
        out.update(outputs_quarter_car.statics(model, options))
    out.update(outputs_rig.statics(model, options["layout"]))
    return out


# ------------------------------------------------------------------ linear
def _parse_linear(obj, where, path, model) -> dict:
    where.keys(obj, path)
    if quarter_car_reason(model) is None:
        return {"method": "quarter_car"}
    if is_disk_stack_isolator(model):
        return {"method": "disk_stack"}
    return {"method": "rig", "n_bodies": model.n_bodies}


def _linear_columns(options) -> list:
    method = options["method"]
    if method == "quarter_car":
        return list(outputs_quarter_car.LINEAR_COLUMNS)
    if method == "disk_stack":
        return list(outputs_disk_stack.LINEAR_COLUMNS)
    return outputs_rig.linear_columns(options["n_bodies"])


def _linear(model, options) -> dict:
    method = options["method"]
    if method == "quarter_car":
        return outputs_quarter_car.linear(model, options)
    if method == "disk_stack":
        return outputs_disk_stack.linear(model, options)
    return outputs_rig.linear(model, options)


# ------------------------------------------------------------------ frequency response
def _fr_offered(model):
    if quarter_car_reason(model) is None or model.transmissibility:
        return None
    return f"model {model.name!r} names no transmissibility (input and output sensors)"


def _parse_fr(obj, where, path, model) -> dict:
    return fr.parse_options(obj, where, path, kind="quarter car" if quarter_car_reason(model) is None else "rig")


# ------------------------------------------------------------------ ride
def _parse_ride(obj, where, path, model) -> dict:
    return outputs_quarter_car.parse_ride(obj, where, path)


OUTPUT_GROUPS: dict = {}


def register_output_group(group: OutputGroup) -> None:
    """Add (or replace) an output group; ``group.offered(model)`` says which models get it."""
    OUTPUT_GROUPS[group.name] = group


def offered_groups(model) -> dict:
    """{name: OutputGroup} of the groups ``model`` gets, in registration order."""
    return {name: g for name, g in OUTPUT_GROUPS.items() if g.offered(model) is None}


def output_group(name: str) -> OutputGroup:
    if name not in OUTPUT_GROUPS:
        raise InputError(f"output group {name!r}: not a study output; known: {sorted(OUTPUT_GROUPS)}")
    return OUTPUT_GROUPS[name]


register_output_group(OutputGroup(
    "statics", always, _parse_statics, _statics_columns, _statics,
    "the static equilibrium of every body and element; a disk stack's QZS band and snap-through, a quarter "
    "car's wheel rate"))
register_output_group(OutputGroup(
    "linear", always, _parse_linear, _linear_columns, _linear,
    "modes at the static equilibrium (Drake Linearize)"))
register_output_group(OutputGroup(
    "frequency_response", _fr_offered, _parse_fr, fr.columns, fr.evaluate,
    "peak transmissibility, its frequency, isolation start, T at f"))
register_output_group(OutputGroup(
    "ride", quarter_car_reason, _parse_ride, outputs_quarter_car.ride_columns, outputs_quarter_car.ride,
    "road attenuation, comfort, travel, tyre load and the bump, as compare"))
