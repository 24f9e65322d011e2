"""Closing the loop with measured data (issue 4; contract ../shared/spec/measurement-format.md).

``calibrate(MEASUREMENT_DIR, OUT_DIR)`` reads a qzs-measurement/1 folder, drives the declared
model with the measured base motion, traces the residual to the missing physics, adds the
effects the data support, refits with the Drake simulation in the
loop, and writes the report, the predictions and model.json (see pipeline).  Modules:

* measurement    -- reading and validating the folder (MeasurementError names file/line/column);
                    static.csv with cycles, signed force, the direction of motion from the path
* errors         -- error_before / error_after exactly as the contract defines them
* signals        -- harmonic (periodic) representation of the measured channels
* noise_model    -- what the sensors add (mains lines detected from the record, drift, broadband)
                    and what the model must explain (forcing harmonics, sub-harmonics): the floor
* model          -- ModelSpec: every parameter the loop can change (SI)
* stack_force    -- the vectorised stack force along its loading path (the physics layer's node solver)
* run_input      -- a run prepared for simulation (harmonic fits, cleaned base motion)
* simulation     -- the Drake diagram driven by the measured base motion: RunEngine (one built
                  diagram per run, damping parameters in the context), simulate_run
* pool           -- the one process pool (Predictor)
* residuals      -- restoring-force surface, the orbit's mean compression, time blocks of one run,
                    signature regression, describing functions, delay
* effects/       -- the registry: one file per effect (parameters, system, candidates, evidence)
* physics_checks -- an effect's signature across runs (delay, friction, gain, resonance, bounds)
* selection      -- forward selection (equation error on held-out runs or blocks of time), rivals
                    compared in simulation on held-out time, backward elimination after the joint refit
* refit          -- output-error refit with the simulation in the loop; parameter statistics
* static_fit     -- the static model along the measured path (friction, backlash, contact, ...)
* report         -- atomic writing of report.json, predictions and plots (``ax=`` drawing helpers)
* pipeline       -- the loop itself (calibrate); apps/calibrate.py is its command line

Systems it adds: qzs_drake.systems.linear_spring_plant.LinearSpringPlant (the linear-spring
rig), systems.linear_spring_plant.PolynomialSpringPlant (nonlinear_stiffness),
systems.combined_damper.CombinedDamper (every relative damping effect in one Python
block), systems.absolute_damper.AbsoluteDamper (damping and friction on the mass velocity,
acts_on "absolute"), systems.sensor_delay.SensorDelay (the sensor_delay effect as a Drake
block).  The calibrated model file: qzs_drake.params.calibrated_model.
"""

from qzs_drake.analyses.calibration.measurement import MeasurementError, read_measurement  # noqa: F401
from qzs_drake.analyses.calibration.pipeline import CalibrationResult, calibrate  # noqa: F401
