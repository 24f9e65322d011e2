"""Design studies and Monte Carlo over the models: grids, space-filling samples and
tolerance studies, run in this process, on a local process pool or on a Dask cluster.

A study file (``spec.py``, schema ``qzs-study/1``) names a model (a model file of any format,
``models.py``: every design is a :class:`~qzs_drake.params.model.RigModel`), design
variables as paths into its document (``paths.py``), a sampling (``sampling.py``:
grid, Monte Carlo, Latin hypercube, Sobol', Saltelli; DIN EN 16983 tolerances,
``tolerances.py``) and the outputs per design, offered by what the model has
(``outputs.py``: ``outputs_rig.py`` for any rig, ``outputs_disk_stack.py`` for a disk stack,
``outputs_quarter_car.py`` for a quarter car, ``frequency_response.py`` with its pluggable
backends; an ``OutputGroup``, ``groups.py``, is registered by ``register_output_group``).
``run_study`` (``runner.py``) evaluates every design with ``evaluate.evaluate_design`` on
an injected executor (``executors.py``), caches each result by the hash of its inputs
(``cache.py``) and returns the tidy table (``results.py``) as a pandas DataFrame::

    from qzs_drake.analyses.study import load_study, run_study
    result = run_study(load_study("seed-000-tolerance"), out_dir="tol_out")
    result.table            # one row per design
    result.summary["targets"]
"""

from qzs_drake.analyses.study.executors import DaskStudyExecutor, ProcessPoolStudyExecutor, SerialExecutor
from qzs_drake.analyses.study.frequency_response import register_frequency_response_backend
from qzs_drake.analyses.study.groups import OutputGroup
from qzs_drake.analyses.study.outputs import register_output_group
from qzs_drake.analyses.study.runner import StudyResult, run_study
from qzs_drake.analyses.study.spec import Study, load_study, parse_study, shipped_studies

__all__ = ["load_study", "parse_study", "shipped_studies", "run_study", "Study", "StudyResult",
           "SerialExecutor", "ProcessPoolStudyExecutor", "DaskStudyExecutor",
           "register_frequency_response_backend", "register_output_group", "OutputGroup"]
