"""Drop-in for the stepped sine: sweep rows by harmonic balance, in the same schema.

    rows = hbm_sweep_rows(params, freqs_hz, amplitude_m, direction="up")

``params``: any parameter set :func:`~qzs_drake.analyses.hbm.models.hb_model` knows (disk stack,
quarter car, calibration ModelSpec) or an HB model itself.  The rows are
``stepped_sine_sweep(...).as_dicts()``'s rows (same keys, same meaning; see
:mod:`~qzs_drake.analyses.hbm.rows` for the extra keys), in the same order: up ascending, down
descending, "both" up then down.  The branches are computed once over the sweep's range
(a margin of 2 % each side).
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from qzs_drake.analyses.hbm.branches import FrequencyResponse, frequency_response
from qzs_drake.analyses.hbm.harmonic_balance import NewtonFailure
from qzs_drake.analyses.hbm.rows import RowSettings, sweep_rows
from qzs_drake.analyses.stepped_sine import check_frequencies
from qzs_drake.analyses.sweep_rows import SweepRows, signal_unit_from_name


def as_model(params, **options):
    from qzs_drake.analyses.hbm.models import MODEL_BUILDERS, hb_model

    return hb_model(params, **options) if type(params).__name__ in MODEL_BUILDERS else params


def hbm_frequency_response(params, freqs_hz: Sequence[float], amplitude_m: float, n_harmonics: int = 9,
                           **options) -> FrequencyResponse:
    """The :class:`~qzs_drake.analyses.hbm.branches.FrequencyResponse` over the range of ``freqs_hz``.

    Parameters
    ----------
    params : parameter set or HB model
        ``DiskStackParameters``, ``QuarterCarParameters``, a calibration ``ModelSpec`` (made
        into a model by :func:`~qzs_drake.analyses.hbm.models.hb_model` with ``options``), or
        a model itself.
    freqs_hz : sequence of float
        The frequencies; the branches cover their range with a 2 % margin each side.
    amplitude_m : float
        Excitation amplitude, m (0-pk).
    n_harmonics : int
        H, harmonics of the forcing frequency.

    Returns
    -------
    FrequencyResponse

    Raises
    ------
    ValueError
        Bad frequencies or amplitude.
    """
    freqs = check_frequencies(freqs_hz)
    if not (isinstance(amplitude_m, (int, float)) and math.isfinite(amplitude_m) and amplitude_m > 0):
        raise ValueError(f"amplitude_m: must be a finite number > 0 (m, 0-pk), got {amplitude_m!r}")
    lo, hi = min(freqs), max(freqs)
    if hi <= lo:
        hi = lo * 1.05
    return frequency_response(as_model(params, **options), float(amplitude_m), lo / 1.02, hi * 1.02, n_harmonics)


def stepped_sine_fallback(params, model, amplitude_m):
    """A time-domain answer for one frequency: the Drake stepped sine (the rig ``compare``/``sweep``
    use) at that frequency, started from the sweep's current state (or the static equilibrium);
    returns its row and the plant's final state."""
    from qzs_drake.analyses.hbm.crosscheck import drake_rig, drake_sweep_settings
    from qzs_drake.analyses.stepped_sine import stepped_sine_sweep

    rig = drake_rig(params, model)
    settings = drake_sweep_settings(model)
    rest = rig.initialize_context

    def answer(frequency_hz, direction, start_state=None):
        plant = rig.parts.plant

        def start(context):
            rest(context)  # the operating point (and the stack's branch memory)
            if start_state is not None:
                plant.GetMyMutableContextFromRoot(context).SetContinuousState(np.asarray(start_state, float))

        rig.initialize_context = start
        result = stepped_sine_sweep(rig, [frequency_hz], amplitude_m, "up", settings)
        row = result.as_dicts()[0]
        row["direction"] = direction
        end = plant.GetMyContextFromRoot(rig.context).get_continuous_state_vector().CopyToVector()
        return row, end

    return answer


def hbm_sweep_rows(params, freqs_hz: Sequence[float], amplitude_m: float, direction: str = "up", n_harmonics: int = 9,
                   settings: RowSettings = RowSettings(), time_domain_fallback: bool = True,
                   **options) -> SweepRows:
    """Rows of an up / down / both sweep by harmonic balance (see the module docstring).  Rows HB
    cannot answer (node snaps, no stable periodic orbit) come from the Drake stepped sine at that
    frequency when ``time_domain_fallback`` and ``params`` is a parameter set (not a bare model).

    Parameters
    ----------
    params : parameter set or HB model
        As for :func:`hbm_frequency_response`.
    freqs_hz : sequence of float
        Sweep frequencies, Hz.
    amplitude_m : float
        Excitation amplitude, m (0-pk).
    direction : {"up", "down", "both"}
    n_harmonics : int
        H, harmonics of the forcing frequency.
    settings : RowSettings
        What each row reports (components threshold, peak-to-peak sampling, H check).
    time_domain_fallback : bool
        Answer the rows HB cannot with the Drake stepped sine (parameter sets only).
    **options
        For :func:`~qzs_drake.analyses.hbm.models.hb_model`: ``excitation``, ``signal``
        (quarter car), ``equilibrium`` (disk stack).

    Returns
    -------
    SweepRows
        A list (:class:`~qzs_drake.analyses.sweep_rows.SweepRows`, with ``to_dataframe()`` and
        ``plot()``) of the rows of ``stepped_sine_sweep(...).as_dicts()`` (``frequency_hz``, ``direction``,
        ``transmissibility_db`` {"first_harmonic", "peak_to_peak", "rms"}, ...) plus
        ``stability``, ``branch_id``, ``largest_multiplier``, ``n_harmonics``, ``h_change_db``.

    Examples
    --------
    A linear isolator (k 1000 N/m, m 1 kg, c 2 N s/m): the rows' first-harmonic
    transmissibility is the closed form sqrt((k^2 + (c w)^2) / ((k - m w^2)^2 + (c w)^2)).

    >>> import numpy as np
    >>> from qzs_drake.analyses.hbm.damper_terms import term
    >>> from qzs_drake.analyses.hbm.isolator_model import linear_spring_model
    >>> model = linear_spring_model(1000.0, 1.0, dampers=[term("viscous", c_n_s_per_m=2.0)])
    >>> rows = hbm_sweep_rows(model, [4.0, 5.0, 6.0], 1e-3, n_harmonics=3)
    >>> w = 2 * np.pi * np.array([r["frequency_hz"] for r in rows])
    >>> closed_db = 10 * np.log10((1000 ** 2 + (2 * w) ** 2) / ((1000 - w ** 2) ** 2 + (2 * w) ** 2))
    >>> got_db = [r["transmissibility_db"]["first_harmonic"] for r in rows]
    >>> bool(np.allclose(got_db, closed_db, atol=1e-6)), [r["stability"] for r in rows]
    (True, ['stable', 'stable', 'stable'])
    """
    model = as_model(params, **options)
    fallback = stepped_sine_fallback(params, model, amplitude_m) if time_domain_fallback and model is not params \
        else None
    signal = getattr(model, "output_signal", None)
    units = {"amplitude_unit": "m", "signal_unit": signal_unit_from_name(getattr(signal, "name", ""))}
    try:
        fr = hbm_frequency_response(model, freqs_hz, amplitude_m, n_harmonics)
    except NewtonFailure as exc:
        if fallback is None:
            raise
        return SweepRows(time_domain_rows(check_frequencies(freqs_hz), direction, fallback,
                                          f"harmonic balance found no periodic solution to start from ({exc}); "
                                          "answered in the time domain"), **units)
    return SweepRows(sweep_rows(fr, check_frequencies(freqs_hz), direction, settings, fallback), **units)


def time_domain_rows(freqs_hz, direction: str, time_domain, reason: str) -> list:
    """Every row of an up / down / both sweep from the time-domain fallback (``sweep_rows``'
    ``time_domain``), each carrying ``reason`` as a warning: the answer when harmonic balance has no
    branch to follow (no periodic solution found at the start of the range)."""
    freqs = sorted(float(f) for f in freqs_hz)
    plan = ([("up", f) for f in freqs] if direction in ("up", "both") else []) + \
           ([("down", f) for f in reversed(freqs)] if direction in ("down", "both") else [])
    rows, state = [], None
    for way, f in plan:
        row, state = time_domain(f, way, state)
        row = dict(row)
        row.update(method="stepped_sine", fallback="time_domain", branch_id=None, branch_kind=None,
                   stability=None, largest_multiplier=None, largest_multiplier_complex=None, n_harmonics=None,
                   h_change_db=None, converged_in_h=None,
                   warnings=list(row.get("warnings") or []) + [reason])
        rows.append(row)
    return rows


def hbm_transmissibility_curves(params, amplitude_mm: float, frequencies_hz: Sequence[float], direction: str = "both", *,
                                excitation: str = "hub", signal: str = "displacement", n_harmonics: int = 9) -> list:
    """The quarter car's ``transmissibility_curves`` (``qzs_drake.analyses.quarter_car_rig``) by harmonic
    balance: one ``TransmissibilityCurve`` per direction, RMS and first-harmonic ratios, ``periodic``
    as the stepped sine means it -- the drop-in for ``compare --method hbm``.

    Parameters
    ----------
    params : QuarterCarParameters
        The car.
    amplitude_mm : float
        Hub (or road) amplitude, mm (0-pk).
    frequencies_hz : sequence of float
        Sweep frequencies, Hz.
    direction : {"up", "down", "both"}
    excitation : {"hub", "road"}
    signal : {"displacement", "acceleration"}
    n_harmonics : int
        H, harmonics of the forcing frequency.

    Returns
    -------
    list of TransmissibilityCurve
        One per direction swept, frequencies ascending.
    """
    from qzs_drake.analyses.quarter_car_rig import TransmissibilityCurve

    rows = hbm_sweep_rows(params, frequencies_hz, amplitude_mm * 1e-3, direction, n_harmonics,
                          excitation=excitation, signal=signal)
    curves = []
    for way in ("up", "down"):
        rs = sorted((r for r in rows if r["direction"] == way), key=lambda r: r["frequency_hz"])
        if not rs:
            continue
        curves.append(TransmissibilityCurve(
            params.name, float(amplitude_mm), way, np.array([r["frequency_hz"] for r in rs]),
            np.array([10.0 ** (r["transmissibility_db"]["rms"] / 20.0) for r in rs]),
            np.array([10.0 ** (r["transmissibility_db"]["first_harmonic"] / 20.0) for r in rs]),
            np.array([r["periodic_at_forcing_period"] for r in rs])))
    return curves
