"""Sweep rows as data: the rows of a stepped-sine or harmonic-balance sweep as a tidy table.

A sweep row is one frequency of one sweep direction, in the schema of
``SweepPoint.as_dict`` (:mod:`qzs_drake.analyses.stepped_sine`; harmonic balance adds its
keys, :mod:`qzs_drake.analyses.hbm.rows`; ``qzs_drake/schemas/sweep-result.schema.json``).
:func:`sweep_rows_dataframe` gives one table row per sweep row, units in the column names and
the same names as the JSON rows (a nested object flattened as below); :class:`SweepRows` is a
list of rows (what ``hbm_sweep_rows`` returns; JSON-identical to a plain list) with
``to_dataframe`` and ``plot``.

Columns (in this order; the harmonic-balance ones only when a row has them):

* ``frequency_hz``: excitation frequency (Hz); ``direction``: ``up`` or ``down`` (``branch`` for a
  branch's solutions);
* ``transmissibility_db``: first-harmonic transmissibility (dB), the measurement contract's
  definition (the row's ``transmissibility_db.first_harmonic``); ``transmissibility_peak_to_peak_db``
  (seed 000's definition); ``transmissibility_rms_db`` (RMS ratio, means removed; seed 001's);
  ``phase_deg`` (first-harmonic phase, output minus input);
* ``periodic_at_forcing_period``, ``steady``, ``period_multiple``, ``steady_tolerance``,
  ``periods_simulated``, ``periods_analysed``: the steady-state check, as in the JSON rows;
* ``amplitude_mm`` and ``amplitude_mm_pk_pk`` (0-pk and pk-pk, mm) when the rig's amplitude is
  in metres, otherwise ``amplitude`` (the rig's unit);
* ``input_first_harmonic_<unit>``, ``output_first_harmonic_<unit>``: first-harmonic amplitudes,
  the suffix from the rig's signal unit (``m_s2``, ``m_s``, ``m``; none if unknown);
* ``components``: labels of the response's spectral lines (``f``, ``2f``, ``f/2`` ...);
* harmonic balance: ``method``, ``stability``, ``branch_id``, ``branch_kind``,
  ``largest_multiplier``, ``n_harmonics``, ``h_change_db``, ``converged_in_h``, ``fallback``;
* ``warnings``: the row's range warnings (a list of text).
"""

from __future__ import annotations

from qzs_drake.plotting.figures import pyplot_axes
from qzs_drake.plotting.frequency_response import plot_sweep

# rig signal units -> column-name suffixes
UNIT_SUFFIXES = {"m/s^2": "m_s2", "m/s2": "m_s2", "m/s": "m_s", "m": "m"}
HBM_KEYS = ("method", "stability", "branch_id", "branch_kind", "largest_multiplier", "n_harmonics",
            "h_change_db", "converged_in_h", "fallback")
_STEADY_KEYS = ("periodic_at_forcing_period", "steady", "period_multiple", "steady_tolerance",
                "periods_simulated", "periods_analysed")


def unit_suffix(unit: str) -> str:
    """Column-name suffix of a signal unit (``"m/s^2"`` -> ``"_m_s2"``; ``""`` if unknown)."""
    key = (unit or "").split(" ")[0]
    return f"_{UNIT_SUFFIXES[key]}" if key in UNIT_SUFFIXES else ""


def signal_unit_from_name(name: str) -> str:
    """The unit a signal's name ends in (``"mass_acc_m_s2"`` -> ``"m/s^2"``), or ``""``."""
    for suffix, unit in (("_m_s2", "m/s^2"), ("_m_s", "m/s"), ("_m", "m"), ("_acceleration", "m/s^2"),
                         ("_velocity", "m/s"), ("_displacement", "m")):
        if str(name).endswith(suffix):
            return unit
    return ""


def is_metres(amplitude_unit: str) -> bool:
    """A rig amplitude unit in metres (``"m (0-pk base displacement)"``)."""
    return str(amplitude_unit or "").split(" ")[0] == "m"


def amplitude_fields(amplitude, amplitude_unit: str = "m") -> dict:
    """A row's amplitude keys: ``amplitude_mm`` (0-pk) and ``amplitude_mm_pk_pk`` for an amplitude
    in metres, else ``amplitude`` (the rig's unit)."""
    if is_metres(amplitude_unit):
        return {"amplitude_mm": amplitude * 1e3, "amplitude_mm_pk_pk": amplitude * 2e3}
    return {"amplitude": amplitude}


def first_harmonic_keys(signal_unit: str = "") -> tuple:
    """The names of a row's first-harmonic amplitudes in ``signal_unit``:
    (``input_first_harmonic_m_s2``, ``output_first_harmonic_m_s2``) for ``"m/s^2"``."""
    s = unit_suffix(signal_unit)
    return f"input_first_harmonic{s}", f"output_first_harmonic{s}"


def row_first_harmonic_keys(row: dict) -> tuple:
    """The first-harmonic keys a row has (input, output), whatever their unit suffix."""
    def find(prefix):
        return next((k for k in row if k == prefix or k.startswith(prefix + "_")), prefix)

    return find("input_first_harmonic"), find("output_first_harmonic")


def sweep_row_record(row: dict, amplitude_unit: str = "m", signal_unit: str = "") -> dict:
    """One sweep row (JSON schema) as one flat table record (see the module docstring).  The units
    name only the columns of a row written without them (an ``amplitude`` in ``amplitude_unit``,
    first harmonics without a unit suffix, in ``signal_unit``)."""
    t = row["transmissibility_db"]
    out = {"frequency_hz": row["frequency_hz"], "direction": row["direction"],
           "transmissibility_db": t["first_harmonic"], "transmissibility_peak_to_peak_db": t["peak_to_peak"],
           "transmissibility_rms_db": t["rms"], "phase_deg": row["phase_deg"]}
    out.update({k: row[k] for k in _STEADY_KEYS})
    if "amplitude_mm" in row:
        out["amplitude_mm"] = row["amplitude_mm"]
        out["amplitude_mm_pk_pk"] = row.get("amplitude_mm_pk_pk", 2.0 * row["amplitude_mm"])
    else:
        out.update(amplitude_fields(row["amplitude"], amplitude_unit))
    names = first_harmonic_keys(signal_unit)
    for key, name in zip(row_first_harmonic_keys(row), names):
        bare = key in ("input_first_harmonic", "output_first_harmonic")  # a row without the unit in its names
        out[name if bare else key] = row[key]
    out["components"] = [c["label"] for c in row.get("components") or []]
    out.update({k: row[k] for k in HBM_KEYS if k in row})
    out["warnings"] = list(row.get("warnings") or [])
    return out


def sweep_rows_dataframe(rows, amplitude_unit: str = "m", signal_unit: str = ""):
    """A ``pandas.DataFrame`` of sweep rows, one table row per sweep row, in their order.

    Parameters
    ----------
    rows : sequence of dict
        Rows in the ``SweepPoint.as_dict`` schema (stepped sine or harmonic balance).
    amplitude_unit : str
        The rig's amplitude unit (``"m ..."``: columns ``amplitude_mm`` and ``amplitude_mm_pk_pk``).
    signal_unit : str
        The input/output signals' unit (``"m/s^2"``, ``"m"`` ...), for the first-harmonic columns' names.

    Returns
    -------
    pandas.DataFrame
        The columns of the module docstring.
    """
    import pandas as pd

    records = [sweep_row_record(r, amplitude_unit, signal_unit) for r in rows]
    if records:
        return pd.DataFrame.from_records(records)
    input_key, output_key = first_harmonic_keys(signal_unit)
    empty = sweep_row_record({"frequency_hz": 0.0, "direction": "", "phase_deg": 0.0,
                              **amplitude_fields(0.0, amplitude_unit),
                              "transmissibility_db": {"first_harmonic": 0.0, "peak_to_peak": 0.0, "rms": 0.0},
                              input_key: 0.0, output_key: 0.0,
                              **{k: None for k in _STEADY_KEYS}}, amplitude_unit, signal_unit)
    return pd.DataFrame(columns=list(empty))


class SweepRows(list):
    """A list of sweep rows (dicts, the JSON schema) that is also a result: ``to_dataframe``, ``plot``.

    It is a ``list``: indexing, iteration and ``json.dumps`` are those of the plain list of rows.
    ``amplitude_unit`` / ``signal_unit`` name the units of the rows' ``amplitude`` and
    first-harmonic amplitudes (for the table's column names).
    """

    def __init__(self, rows=(), amplitude_unit: str = "m", signal_unit: str = ""):
        super().__init__(rows)
        self.amplitude_unit = amplitude_unit
        self.signal_unit = signal_unit

    def to_dataframe(self):
        """The rows as a tidy ``pandas.DataFrame`` (:func:`sweep_rows_dataframe`)."""
        return sweep_rows_dataframe(self, self.amplitude_unit, self.signal_unit)

    def plot(self, ax=None):
        """Transmissibility against frequency
        (:func:`qzs_drake.plotting.frequency_response.plot_sweep`) on ``ax`` (pyplot's current Axes if
        None); returns the Axes drawn on."""
        return plot_sweep({"rows": list(self)}, ax=pyplot_axes() if ax is None else ax)
