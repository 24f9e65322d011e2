"""qzs_drake: quasi-zero-stiffness isolators and suspensions on Drake.

Layers (data flows one way, top to bottom):

1. ``qzs_drake.physics``   pure force laws of springs, stacks and roads (SI units)
2. ``qzs_drake.elements``  one class per element of a rig (a registry): its parameters, its
                           nodes, its force law for every scalar type
3. ``qzs_drake.params``    the one description of a rig (``RigModel``: bodies, elements,
                           excitation, sensors), its statics and its files
4. ``qzs_drake.systems``   Drake LeafSystems (TemplateSystem: float and AutoDiffXd)
5. ``qzs_drake.diagrams``  ``build_rig_diagram(model)`` and the integrator defaults
6. ``qzs_drake.analyses``  time domain, harmonic balance, linearisation, calibration, studies
7. ``qzs_drake.apps``      the ``python -m qzs_drake.<command>`` programs

Model files are JSON (``qzs-model/1``; the older ``qzs-disk-stack/1``, ``qzs-quarter-car/1`` and
``qzs-calibrated-model/1`` still load) in ``qzs_drake/params``; their JSON Schemas, and those of
every other file format, are in ``qzs_drake/schemas``.  Entry points:

* the model: ``qzs_drake.params.model_file.load_model`` (a shipped name or any model file);
* Drake: ``qzs_drake.diagrams.rig.build_rig_diagram``, ``qzs_drake.diagrams.simulation.make_simulator``;
* analyses: ``qzs_drake.analyses.linearization.linearize``, ``qzs_drake.analyses.stepped_sine.stepped_sine_sweep``
  (with ``analyses.rig_harmonic.harmonic_rig``), ``qzs_drake.analyses.hbm.sweep.hbm_sweep_rows``,
  ``qzs_drake.analyses.study.run_study``, ``qzs_drake.analyses.quarter_car_comparison.run_comparison``,
  ``qzs_drake.analyses.calibration.calibrate``.

Examples
--------
Seed 000's isolator linearised about its static equilibrium: the natural frequency is
sqrt(k / m) / (2 pi) with k the stack's tangent stiffness under the load m g.

>>> import math
>>> from qzs_drake.params.model_file import load_model
>>> from qzs_drake.analyses.linearization import linearize_disk_stack
>>> model = load_model("seed-000", mass_kg=10.7)
>>> report = linearize_disk_stack(model)
>>> state = model.stack.stable_equilibria_for_load(model.mass_kg * model.gravity_m_s2)[0]
>>> f_n = math.sqrt(state.stack_stiffness_n_per_m / model.mass_kg) / (2 * math.pi)
>>> math.isclose(report.undamped_natural_frequency_hz, f_n, rel_tol=1e-9)
True
"""

__version__ = "0.1.0"
