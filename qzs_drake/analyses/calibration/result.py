"""A calibration's result as data: the report (``report.json``) as a mapping, a tidy table and a plot.

:class:`CalibrationResult` wraps a calibration report (the dict ``calibrate()`` writes as
``report.json``, format ``qzs-calibration-report/1``).  Mapping access reads the report
(``result["error_after"]``, ``result.keys()``), as the report dict did.  What
:func:`~qzs_drake.analyses.calibration.pipeline.calibrate` returns is a subclass (a dataclass
that also holds the measurement, the models and the predictions); a report read back from disk
is wrapped directly::

    import json
    result = CalibrationResult(json.loads(Path("out/report.json").read_text()))
    result.to_dataframe()        # one row per run (and static test) x before/after
    result.plot()                # error (dB) of each run, before and after
"""

from __future__ import annotations

import math
from collections.abc import Mapping

from qzs_drake.plotting.calibration import plot_run_errors
from qzs_drake.plotting.figures import pyplot_axes

PHASES = ("before", "after")
COLUMNS = ("kind", "file", "f_hz", "phase", "transmissibility_error_db", "nrmse", "noise_floor_nrmse",
           "broadband_floor_nrmse", "rms_residual_n")


def report_records(report: Mapping) -> list:
    """The rows of :meth:`CalibrationResult.to_dataframe` as dicts (``COLUMNS``)."""
    nan = math.nan
    out = []
    for run in report.get("runs") or []:
        for phase in PHASES:
            out.append({"kind": "run", "file": run["file"], "f_hz": run["frequency_hz"], "phase": phase,
                        "transmissibility_error_db": run[f"error_{phase}_db"], "nrmse": run[f"nrmse_{phase}"],
                        "noise_floor_nrmse": run.get("noise_floor_nrmse", nan),
                        "broadband_floor_nrmse": run.get("broadband_floor_nrmse", nan), "rms_residual_n": nan})
    if report.get("static_error_before") is not None:
        static_file = (report.get("static_test") or {}).get("file")
        for phase in PHASES:
            err = report.get(f"static_error_{phase}") or {}
            out.append({"kind": "static_test", "file": static_file, "f_hz": nan, "phase": phase,
                        "transmissibility_error_db": nan,
                        "nrmse": nan if err.get("nrmse") is None else err["nrmse"],
                        "noise_floor_nrmse": nan, "broadband_floor_nrmse": nan,
                        "rms_residual_n": nan if err.get("rms_residual_n") is None else err["rms_residual_n"]})
    return out


class CalibrationResult(Mapping):
    """A calibration report with ``to_dataframe()`` and ``plot()``; reads like the report dict.

    Parameters
    ----------
    report : Mapping
        The calibration report (``report.json``'s content).
    """

    def __init__(self, report: Mapping):
        self.report = report

    # -- the report, as a read-only mapping (what calibrate() returned before: report access)
    def __getitem__(self, key):
        return self.report[key]

    def __iter__(self):
        return iter(self.report)

    def __len__(self) -> int:
        return len(self.report)

    def __bool__(self) -> bool:  # a result, even of an empty report
        return True

    def to_json_dict(self) -> dict:
        """The report, as ``report.json`` holds it."""
        return dict(self.report)

    def to_dataframe(self):
        """The errors before and after calibration, one row per run (and static test) and phase.

        Columns: ``kind`` (``run`` or ``static_test``), ``file``, ``f_hz`` (the run's excitation
        frequency), ``phase`` (``before``: the declared model; ``after``: the calibrated one),
        ``transmissibility_error_db`` (20 log10 T_model / T_measured, dB), ``nrmse`` (the run's
        waveform NRMSE; the static test's force NRMSE), ``noise_floor_nrmse`` and
        ``broadband_floor_nrmse`` (what a perfect model scores), ``rms_residual_n`` (static test,
        N).  NaN where a column does not apply.  The values are the report's.

        Returns
        -------
        pandas.DataFrame
        """
        import pandas as pd

        return pd.DataFrame.from_records(report_records(self.report), columns=list(COLUMNS))

    def plot(self, ax=None):
        """Each run's transmissibility error (dB) against frequency, before and after
        (:func:`qzs_drake.plotting.calibration.plot_run_errors`) on ``ax`` (pyplot's current Axes if
        None); returns the Axes drawn on."""
        return plot_run_errors(self.report, ax=pyplot_axes() if ax is None else ax)
