"""An output group of a study: what it computes for a design and how its options are read.

In a module of its own, imported by the group definitions (``outputs.py``) and by what reads
studies (``models.py``, ``spec.py``), so that none of them imports another in a circle.

A group is offered for a model by what the model *has* (a transmissibility, one disk stack, the
shape of a quarter car), not by the format of its file: ``offered(model)`` is None when the
group applies to the :class:`~qzs_drake.params.model.RigModel` and otherwise says why not.
``parse(obj, where, path, model)`` checks the study file's options of the group against the
study's nominal model and returns them as plain data (JSON-able: they are part of each
design's hash and travel with its task), including whatever the group's columns depend on (the
names of the model's bodies and elements), so ``columns(options)`` names the outputs without
the model and ``evaluate(model, options)`` computes them for one design's RigModel (values:
float, int, bool, str, or None for "not defined for this design").
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable


@dataclass(frozen=True)
class OutputGroup:
    """One group of outputs (see the module docstring)."""

    name: str
    offered: Callable  # (model) -> None | str (why the group does not apply)
    parse: Callable  # (obj, where, path, model) -> options
    columns: Callable  # (options) -> [name]
    evaluate: Callable  # (model, options) -> {name: value}
    description: str = ""


def always(model) -> None:
    """``offered`` of a group that applies to every model."""
    return None
