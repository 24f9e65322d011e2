"""Closing the loop with measured data (issue 4; contract ../shared/spec/measurement-format.md).

``calibrate(MEASUREMENT_DIR, OUT_DIR)`` reads a qzs-measurement/1 folder, drives the declared
model with the measured base motion, traces the residual to the missing physics, adds the
effects from the vocabulary that the data support, refits with the Drake simulation in the
loop, and writes the report (see pipeline).  Modules:

* measurement -- reading and validating the folder (MeasurementError names file/line/column)
* errors      -- error_before / error_after exactly as the contract defines them
* signals     -- harmonic (periodic) representation of the measured channels
* model       -- ModelSpec, the Drake diagram driven by the measured base motion, Predictor
* residuals   -- restoring-force surface, signature regression, describing functions, delay
* effects     -- the vocabulary: candidates and their parameters (adds viscous_damping and
                 bottoming_contact to the contract's names)
* selection   -- forward selection with held-out runs and a noise threshold
* refit       -- output-error refit with the simulation in the loop
* static_fit  -- the stack's static model against a force-deflection test
* report      -- atomic writing of report.json, predictions and plots
* pipeline    -- the loop itself (calibrate); apps/calibrate.py is its command line

Systems it adds: qzs_drake.systems.linear_spring_plant.LinearSpringPlant (the linear-spring
rig), systems.combined_damper.CombinedDamper (every damping effect in one Python block),
systems.sensor_delay.SensorDelay (the sensor_delay effect as a Drake block).
"""

from qzs_drake.analyses.calibration.measurement import MeasurementError, read_measurement  # noqa: F401
from qzs_drake.analyses.calibration.pipeline import CalibrationResult, calibrate  # noqa: F401
