"""The harmonic-balance model of a rig: one :class:`~qzs_drake.analyses.hbm.network_model.NetworkModel`
for every :class:`~qzs_drake.params.model.RigModel`.

``hb_model(model)`` takes what :func:`qzs_drake.params.model_file.load_model` returns for any
model file (``qzs-model/1``, ``qzs-disk-stack/1``, ``qzs-quarter-car/1``, a calibration's
``qzs-calibrated-model/1``); ``excitation="hub"`` drives a quarter car at its wheel hub (seed
001 Sec. 6: ``model.with_prescribed_body("unsprung")``, the tyre dropped), ``"road"`` at
the road under its tyre.  ``load_hb_model(name_or_path, **overrides)`` reads and builds in
one step.  Anything harmonic balance cannot represent is refused (``InputError``, exit 2,
naming the element and its type).
"""

from __future__ import annotations

from pathlib import Path

from qzs_drake.analyses.hbm.network_model import NetworkModel
from qzs_drake.errors import InputError
from qzs_drake.params.model import RigModel
from qzs_drake.params.model_file import load_model

EXCITATIONS = ("hub", "road")
#: the body a quarter car's hub drive prescribes (seed 001 Sec. 6), and the node its tyre stands on
HUB_BODY = "unsprung"
ROAD_NODE = "road"


def is_quarter_car(model: RigModel) -> bool:
    """A road-excited network with a wheel body (``unsprung``) on the road: a quarter car."""
    return model.is_body(HUB_BODY) and model.excitation.node == ROAD_NODE


def hub_driven(model: RigModel) -> RigModel:
    """The quarter car with its wheel hub's motion prescribed (seed 001 Sec. 6, ``HubDrivenSprungMass``):
    the ``unsprung`` body becomes the excitation node ``hub``, the tyre is dropped."""
    if not is_quarter_car(model):
        raise InputError(f"excitation 'hub': model {model.name!r} is not a quarter car (no body {HUB_BODY!r} on a "
                         f"{ROAD_NODE!r} excitation; its excitation node is {model.excitation.node!r})")
    return model.with_prescribed_body(HUB_BODY, "hub")


def hb_model(model, equilibrium=None, excitation: str | None = None, signal: str | None = None) -> NetworkModel:
    """The harmonic-balance model of a rig.

    Parameters
    ----------
    model : RigModel or NetworkModel
        A rig description (``load_model``); a NetworkModel is returned as it is (no options).
    equilibrium : "lowest", "highest" or int, optional
        The static equilibrium the orbits start from (a snap-through stack has several);
        default "lowest".
    excitation : {"hub", "road"}, optional
        A quarter car: driven at the hub (the tyre dropped) or at the road.  None: the model's
        own excitation node.  Refused for a model that is not a quarter car.
    signal : {"displacement", "velocity", "acceleration"}, optional
        Read both transmissibility sensors in this quantity (default: the sensors' own).

    Returns
    -------
    NetworkModel

    Raises
    ------
    qzs_drake.errors.InputError
        Not a rig description, a bad option, or an element harmonic balance cannot represent.

    Examples
    --------
    >>> m = hb_model(load_model("dmax"), excitation="road")
    >>> type(m).__name__, m.n_dof, m.output_signal.name
    ('NetworkModel', 2, 'chassis_displacement')
    >>> hb_model(load_model("dmax"), excitation="hub").n_dof
    1
    >>> hb_model(object())  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    qzs_drake.errors.InputError: model: harmonic balance needs a RigModel (...load_model), got object
    """
    if isinstance(model, NetworkModel):
        if excitation is not None or signal is not None or equilibrium not in (None, model.equilibrium):
            raise InputError("hb_model: options apply to a RigModel; a NetworkModel is already built")
        return model
    if not isinstance(model, RigModel):
        raise InputError(f"model: harmonic balance needs a RigModel (qzs_drake.params.model_file.load_model), got "
                         f"{type(model).__name__}")
    if excitation is not None and excitation not in EXCITATIONS:
        raise InputError(f"excitation: must be one of {list(EXCITATIONS)}, got {excitation!r}")
    if excitation == "hub":
        model = hub_driven(model)
    elif excitation == "road" and not is_quarter_car(model):
        raise InputError(f"excitation 'road': model {model.name!r} is not a quarter car (its excitation node is "
                         f"{model.excitation.node!r})")
    return NetworkModel(model, "lowest" if equilibrium is None else equilibrium, signal)


def load_hb_model(name_or_path: str | Path, equilibrium=None, excitation: str | None = None,
                  signal: str | None = None, **overrides) -> NetworkModel:
    """``hb_model(load_model(name_or_path, **overrides), ...)``: a shipped name or a model file of any
    schema (``qzs_drake.params.model_file.load_model``; overrides ``mass_kg``, ``c_n_s_per_m``,
    ``mu`` and a quarter car's own; None values ignored).

    Examples
    --------
    >>> m = load_hb_model("seed-000", mass_kg=11.2)
    >>> m.mass_kg, [e.TYPE for e in m.elements]
    (11.2, ['disk_stack', 'viscous'])
    """
    return hb_model(load_model(name_or_path, **overrides), equilibrium, excitation, signal)
