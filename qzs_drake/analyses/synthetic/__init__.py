"""Synthetic measurements: a ``qzs-measurement/1`` folder from any model, for testing a pipeline.

The declared model (what meta.json says), the TRUE model (declared plus chosen effects:
``effects.EFFECTS``), stepped-sine runs, sensor noise, mains hum, drift, shaker
distortion, accelerometer and/or displacement channels, an optional static test, and a
seed that makes it reproducible::

    from qzs_drake.analyses.synthetic import SyntheticMeasurementConfig, write_synthetic_measurement
    config = SyntheticMeasurementConfig.from_dict({
        "model": {"parameters": "seed-000"},
        "effects": [{"effect": "coulomb_friction", "parameters": {"force_n": 1.0}}],
        "runs": {"frequencies_hz": [4, 8, 16], "amplitude_mm_pk_pk": 0.5},
        "sensors": {"acc_noise_rms_m_s2": 0.004}, "seed": 1})
    result = write_synthetic_measurement(config, "my-synthetic-rig")

The declared model (``declared.DeclaredModel``) and the true one are
:class:`~qzs_drake.params.model.RigModel` s: the truth is the declared isolator with each
effect's change (an element added, the body's mass, a disk of the stack, a sensor term),
and ``hysteresis`` adds a Bouc-Wen element (``effects`` module docstring).  It simulates
with the project's own Drake diagram (``diagrams.rig.build_rig_diagram``: the elements'
own laws), so it shares the project's physics and is NOT an independent truth for
validating the calibration loop (the tests keep their own, ``tests/calibration_truth.py``).
It is for users who want data of known content to test their own pipeline.
"""

from qzs_drake.analyses.synthetic.config import (DriftSpec, HumSpec, RunPlan, SensorSpec, ShakerSpec,
                                                 StaticTestSpec, SyntheticMeasurementConfig, load_config)
from qzs_drake.analyses.synthetic.declared import DeclaredModel
from qzs_drake.analyses.synthetic.effects import EFFECTS, Effect, effect_from_dict, make_effect
from qzs_drake.analyses.synthetic.generator import (SyntheticMeasurement, SyntheticRun, build_true_model,
                                                    write_synthetic_measurement)

__all__ = ["DeclaredModel", "DriftSpec", "EFFECTS", "Effect", "HumSpec", "RunPlan", "SensorSpec", "ShakerSpec",
           "StaticTestSpec", "SyntheticMeasurement", "SyntheticMeasurementConfig", "SyntheticRun",
           "build_true_model", "effect_from_dict", "load_config", "make_effect", "write_synthetic_measurement"]
