"""Closing the loop with measured data (issue 4; contract ../shared/spec/measurement-format.md).

``calibrate(MEASUREMENT_DIR, OUT_DIR)`` reads a qzs-measurement/1 folder, drives the declared
model with the measured base motion, traces the residual to the missing physics, adds the
effects the data support, refits with the Drake simulation in the
loop, and writes the report, the predictions and model.json (see pipeline).

The model is the one model of the rig (docs/one_model.md): a
:class:`~qzs_drake.params.model.RigModel` (meta.json's declared isolator), simulated by
:func:`qzs_drake.diagrams.rig.build_rig_diagram`; every effect the loop finds is an element
of it (or a term of its mass sensor), and model.json is its ``qzs-model/1`` document, which
``load_model`` (sweep, frf, linearize, study) reads.  Modules:

* measurement    -- reading and validating the folder (MeasurementError names file/line/column);
                    static.csv with cycles, signed force, the direction of motion from the path;
                    the declared RigModel (measurement.declared_model)
* errors         -- error_before / error_after exactly as the contract defines them
* signals        -- harmonic (periodic) representation of the measured channels
* noise_model    -- what the sensors add (mains lines detected from the record, drift, broadband)
                    and what the model must explain (forcing harmonics, sub-harmonics): the floor
* model_forces   -- the RigModel on arrays: every element's force on the mass (its own law; the
                    disk stack on its loading path), the static compression, the sensor terms
* data_quality   -- checks of the measured channels before any fit (clipping, swapped or implausible
                    channels, degenerate static tests, the time column of every line)
* run_input      -- a run prepared for simulation (harmonic fits, cleaned base motion)
* simulation     -- the Drake diagram driven by the measured base motion: RunEngine (built
                  diagrams per run and structure, every parameter in the context), simulate_run
* pool           -- the one process pool (Predictor)
* residuals      -- restoring-force surface, the orbit's mean compression, time blocks of one run,
                    signature regression, describing functions, delay
* effects/       -- the registry: one file per effect (the element it adds or refits, its
                    candidates, evidence)
* physics_checks -- an effect's signature across runs (delay, friction, gain, resonance, bounds)
* selection      -- forward selection (equation error on held-out runs or blocks of time), rivals
                    compared in simulation on held-out time, backward elimination after the joint refit
* refit          -- output-error refit with the simulation in the loop; parameter statistics
* static_fit     -- the static model along the measured path (friction, backlash, contact, ...)
* static_split   -- the static test's loading/unloading split
* report         -- atomic writing of report.json, predictions and plots (``ax=`` drawing helpers)
* pipeline       -- the loop itself (calibrate); apps/calibrate.py is its command line
"""

from qzs_drake.analyses.calibration.measurement import MeasurementError, read_measurement  # noqa: F401
from qzs_drake.analyses.calibration.pipeline import CalibrationResult, calibrate  # noqa: F401
