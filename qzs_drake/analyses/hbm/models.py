"""The harmonic-balance model for a parameter set: a registry by parameter type.

``hb_model(params)`` accepts what the project's loaders return: ``DiskStackParameters``
(``load_disk_stack_parameters``: the disk-stack isolator), ``QuarterCarParameters``
(``load_quarter_car_parameters``: hub- or road-driven), or a calibration ``ModelSpec``
(disk stack or linear spring, with every damping effect of the calibration vocabulary).
``load_model(name_or_path)`` reads a shipped name or a file through those loaders
(schemas qzs-disk-stack/1 and qzs-quarter-car/1).
"""

from __future__ import annotations

from pathlib import Path

from qzs_drake.analyses.hbm.damper_terms import term
from qzs_drake.analyses.hbm.isolator_model import IsolatorModel, LinearSpring, StackSpring, disk_stack_model
from qzs_drake.analyses.hbm.quarter_car_model import HubDrivenModel, RoadDrivenModel
from qzs_drake.errors import InputError


def _quarter_car(params, excitation="hub", signal="displacement", **_):
    if excitation not in ("hub", "road"):
        raise InputError(f"excitation: 'hub' or 'road', got {excitation!r}")
    return (HubDrivenModel if excitation == "hub" else RoadDrivenModel)(params, signal)


def _disk_stack(params, equilibrium="lowest", **_):
    return disk_stack_model(params, equilibrium=equilibrium)


def _model_spec(spec, **_):
    """A calibration ModelSpec: its spring, and its damping as one combined term (the CombinedDamper law)."""
    from qzs_drake.systems.combined_damper import PARAMETER_NAMES

    spring = StackSpring(spec.stack) if spec.stack is not None else LinearSpring(spec.linear_stiffness_n_per_m)
    dampers = [term("combined", **dict(zip(PARAMETER_NAMES, spec.damper_parameters)))] if spec.has_damping else []
    return IsolatorModel(spring, spec.mass_kg, spec.gravity_m_s2, dampers, name="calibrated model")


MODEL_BUILDERS = {"DiskStackParameters": _disk_stack, "QuarterCarParameters": _quarter_car,
                  "ModelSpec": _model_spec}


def hb_model(params, **options):
    """The HB model of ``params`` (see the module docstring); ``options``: ``excitation`` ("hub"/"road")
    and ``signal`` ("displacement"/"acceleration") for a quarter car, ``equilibrium`` for a stack.

    Parameters
    ----------
    params : DiskStackParameters, QuarterCarParameters or ModelSpec
        A parameter set (a registry by type: ``MODEL_BUILDERS``).
    **options
        ``excitation``, ``signal`` (quarter car); ``equilibrium`` (disk stack).

    Returns
    -------
    HB model
        ``IsolatorModel`` (1 DOF), ``HubDrivenModel`` (1 DOF) or ``RoadDrivenModel`` (2 DOF).

    Raises
    ------
    qzs_drake.errors.InputError
        A type with no model, or a bad option.

    Examples
    --------
    >>> m = hb_model(load_parameters("dmax"), excitation="road")
    >>> type(m).__name__, m.n_dof
    ('RoadDrivenModel', 2)
    >>> hb_model(object())
    Traceback (most recent call last):
    ...
    qzs_drake.errors.InputError: model: no harmonic-balance model for object; known: ['DiskStackParameters', 'ModelSpec', 'QuarterCarParameters']
    """
    builder = MODEL_BUILDERS.get(type(params).__name__)
    if builder is None:
        raise InputError(f"model: no harmonic-balance model for {type(params).__name__}; known: "
                         f"{sorted(MODEL_BUILDERS)}")
    return builder(params, **options)


def load_parameters(name_or_path: str | Path, **overrides):
    """A shipped name or a parameter file, through the project's loaders (disk stack first, then
    quarter car); the error names the file and both schemas when neither reads it.

    Parameters
    ----------
    name_or_path : str or Path
        A shipped set ("seed-000", "traditional", "dmax", ...) or a parameter file.
    **overrides
        ``mass_kg``, ``c_n_s_per_m``, ``mu`` (disk stack); ``sprung_mass_kg``,
        ``damping_n_s_per_m`` (quarter car); None values are ignored.

    Returns
    -------
    DiskStackParameters or QuarterCarParameters

    Raises
    ------
    qzs_drake.errors.InputError
        Neither loader reads it (both messages included).

    Examples
    --------
    >>> type(load_parameters("seed-000", mass_kg=11.2)).__name__
    'DiskStackParameters'
    >>> load_parameters("traditional").name
    'traditional'
    """
    from qzs_drake.params.disk_stack_params import load_disk_stack_parameters
    from qzs_drake.params.loading import ParameterError
    from qzs_drake.params.quarter_car_params import load_quarter_car_parameters

    errors = []
    for loader, keys in ((load_disk_stack_parameters, ("mass_kg", "c_n_s_per_m", "mu")),
                         (load_quarter_car_parameters, ("sprung_mass_kg", "damping_n_s_per_m"))):
        try:
            return loader(name_or_path, **{k: v for k, v in overrides.items() if k in keys and v is not None})
        except ParameterError as exc:
            errors.append(str(exc))
    raise InputError(f"model {name_or_path!r}: not a readable parameter set: " + " | ".join(errors))
