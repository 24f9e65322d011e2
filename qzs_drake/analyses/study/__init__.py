"""Design studies and Monte Carlo over the models: grids, space-filling samples and
tolerance studies, run in this process, on a local process pool or on a Dask cluster.

A study file (``spec.py``, schema ``qzs-study/1``) names a model (a parameter set), design
variables as paths into its parameter file (``paths.py``), a sampling (``sampling.py``:
grid, Monte Carlo, Latin hypercube, Sobol', Saltelli; DIN EN 16983 tolerances,
``tolerances.py``) and the outputs per design (``outputs_disk_stack.py``,
``outputs_quarter_car.py``, ``frequency_response.py`` with its pluggable backends).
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
from qzs_drake.analyses.study.models import register_model_kind
from qzs_drake.analyses.study.runner import StudyResult, run_study
from qzs_drake.analyses.study.spec import Study, load_study, parse_study, shipped_studies

__all__ = ["load_study", "parse_study", "shipped_studies", "run_study", "Study", "StudyResult",
           "SerialExecutor", "ProcessPoolStudyExecutor", "DaskStudyExecutor",
           "register_frequency_response_backend", "register_model_kind"]
