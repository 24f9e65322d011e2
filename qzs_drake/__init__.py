"""qzs_drake: quasi-zero-stiffness isolators and suspensions on Drake.

Layers (data flows one way, top to bottom):

1. ``qzs_drake.physics``   pure functions of springs, stacks and roads (SI units)
2. ``qzs_drake.systems``   Drake LeafSystems (TemplateSystem: float and AutoDiffXd)
3. ``qzs_drake.diagrams``  builder functions that wire systems and loggers
4. ``qzs_drake.analyses``  linearisation, frequency response, metrics, calibration
5. ``qzs_drake.apps``      the ``python -m qzs_drake.<command>`` programs

Parameter sets are JSON data files in ``qzs_drake/params`` (their JSON Schemas, and those of
every other file format, are in ``qzs_drake/schemas``).  Entry points:

* parameters: ``qzs_drake.params.disk_stack_params.load_disk_stack_parameters``,
  ``qzs_drake.params.quarter_car_params.load_quarter_car_parameters``;
* diagrams: ``qzs_drake.diagrams.disk_stack.build_disk_stack_diagram``,
  ``qzs_drake.diagrams.quarter_car.build_quarter_car_diagram``,
  ``qzs_drake.diagrams.simulation.make_simulator``;
* analyses: ``qzs_drake.analyses.linearization.linearize_disk_stack``,
  ``qzs_drake.analyses.stepped_sine.stepped_sine_sweep`` (with
  ``analyses.disk_stack_rig.disk_stack_rig`` / ``analyses.quarter_car_rig.quarter_car_rig``),
  ``qzs_drake.analyses.hbm.sweep.hbm_sweep_rows``, ``qzs_drake.analyses.study.run_study``,
  ``qzs_drake.analyses.quarter_car_comparison.run_comparison``,
  ``qzs_drake.analyses.calibration.calibrate``.

Examples
--------
Seed 000's isolator linearised about its static equilibrium: the natural frequency is
sqrt(k / m) / (2 pi) with k the stack's tangent stiffness under the load m g.

>>> import math
>>> from qzs_drake.params.disk_stack_params import load_disk_stack_parameters
>>> from qzs_drake.analyses.linearization import linearize_disk_stack
>>> params = load_disk_stack_parameters("seed-000", mass_kg=10.7)
>>> report = linearize_disk_stack(params)
>>> state = params.stack.stable_equilibria_for_load(params.mass_kg * params.gravity_m_s2)[0]
>>> f_n = math.sqrt(state.stack_stiffness_n_per_m / params.mass_kg) / (2 * math.pi)
>>> math.isclose(report.undamped_natural_frequency_hz, f_n, rel_tol=1e-9)
True
"""

__version__ = "0.1.0"
