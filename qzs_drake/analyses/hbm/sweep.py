"""Drop-in for the stepped sine: sweep rows by harmonic balance, in the same schema.

    rows = hbm_sweep_rows(model, freqs_hz, amplitude_m, direction="up")

``model``: a rig description (:class:`~qzs_drake.params.model.RigModel`, from
``qzs_drake.params.model_file.load_model``: disk stack, quarter car, two-mass isolator,
calibrated model), made into its :class:`~qzs_drake.analyses.hbm.network_model.NetworkModel`
by :func:`~qzs_drake.analyses.hbm.models.hb_model`, or an HB model itself.  The rows are
``stepped_sine_sweep(...).as_dicts()``'s rows (same keys, same meaning; see
:mod:`~qzs_drake.analyses.hbm.rows` for the extra keys), in the same order: up ascending, down
descending, "both" up then down.  The branches are computed once over the sweep's range
(a margin of 2 % each side).

Sensor terms.  A transmissibility sensor's gain and delay (``sensor_gain``, ``sensor_delay``)
are not part of the dynamics; :func:`apply_sensor_terms` applies them to the harmonic-balance
rows, as the Drake rig applies them to its records (``qzs_drake.analyses.rig_harmonic``): the
three transmissibilities gain 20 log10(g_out / g_in) dB, the phase
-360 f (tau_out - tau_in) degrees, the signals' amplitudes their sensor's gain, each
component's phase its sensor's delay; such rows carry ``sensor_terms`` (the terms applied).
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from qzs_drake.analyses.hbm.branches import FrequencyResponse, frequency_response
from qzs_drake.analyses.hbm.crosscheck import drake_rig, drake_sweep_settings
from qzs_drake.analyses.hbm.harmonic_balance import NewtonFailure
from qzs_drake.analyses.hbm.models import hb_model
from qzs_drake.analyses.hbm.network_model import NetworkModel
from qzs_drake.analyses.hbm.rows import DIRECTIONS, RowSettings, sweep_rows, time_domain_row
from qzs_drake.analyses.hbm.stepping import stepped_sweep_rows
from qzs_drake.analyses.quarter_car_rig import TransmissibilityCurve
from qzs_drake.analyses.stepped_sine import check_frequencies, stepped_sine_sweep
from qzs_drake.analyses.sweep_rows import SweepRows, row_first_harmonic_keys, signal_unit_from_name
from qzs_drake.params.model import RigModel

_DB_KEYS = ("first_harmonic", "peak_to_peak", "rms")


def as_model(model, **options):
    """The HB model of ``model``: a RigModel through :func:`~qzs_drake.analyses.hbm.models.hb_model`
    (``options``: ``equilibrium``, ``excitation``, ``signal``; None values ignored), any other model as it
    is."""
    options = {k: v for k, v in options.items() if v is not None}
    if isinstance(model, RigModel):
        return hb_model(model, **options)
    if options:
        raise ValueError(f"options {sorted(options)} apply to a RigModel; {getattr(model, 'name', model)!r} is "
                         f"already an HB model")
    return model


def hbm_frequency_response(model, freqs_hz: Sequence[float], amplitude_m: float, n_harmonics: int = 9,
                           start_below: bool = False, **options) -> FrequencyResponse:
    """The :class:`~qzs_drake.analyses.hbm.branches.FrequencyResponse` over the range of ``freqs_hz``.

    Parameters
    ----------
    model : RigModel or HB model
        A rig description (made into its NetworkModel by
        :func:`~qzs_drake.analyses.hbm.models.hb_model` with ``options``), or an HB model.
    freqs_hz : sequence of float
        The frequencies; the branches cover their range with a 2 % margin each side.
    amplitude_m : float
        Excitation amplitude, m (0-pk).
    n_harmonics : int
        H, harmonics of the forcing frequency.
    start_below : bool
        Where no solution is found from rest at the start of the range, start lower and continue up
        into it (:func:`~qzs_drake.analyses.hbm.branches.frequency_response`).

    Returns
    -------
    FrequencyResponse
        Its branches are the dynamics' own: the sensor terms are applied to rows
        (:func:`apply_sensor_terms`), not here.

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
    return frequency_response(as_model(model, **options), float(amplitude_m), lo / 1.02, hi * 1.02, n_harmonics,
                              start_below=start_below)


def stepped_sine_fallback(model: NetworkModel, amplitude_m):
    """A time-domain answer for one frequency: the Drake stepped sine of the same rig
    (``crosscheck.drake_rig``: the RigModel's own diagram, the sensors' terms applied there) at
    that frequency, started from the sweep's current state [q, q', z] (or the static
    equilibrium); returns its row and the rig's final state."""
    rig = drake_rig(model.model, model)
    settings = drake_sweep_settings(model)
    rest = rig.initialize_context
    parts = rig.parts
    n, s = model.n_dof, model.n_internal

    def answer(frequency_hz, direction, start_state=None):
        def start(context):
            rest(context)  # the operating point (and the stacks' branch memory)
            if start_state is not None:
                x = np.asarray(start_state, dtype=float)
                states = model.internal_states_by_element(x[2 * n:2 * n + s]) if s else None
                parts.set_state(context, x[:n], x[n:2 * n], states)

        rig.initialize_context = start
        result = stepped_sine_sweep(rig, [frequency_hz], amplitude_m, "up", settings)
        row = result.as_dicts()[0]
        row["direction"] = direction
        end = parts.plant.GetMyContextFromRoot(rig.context).get_continuous_state_vector().CopyToVector()
        if s:
            forces = parts.forces.GetMyContextFromRoot(rig.context).get_continuous_state_vector().CopyToVector()
            end = np.concatenate([end, forces])
        return row, end

    return answer


def apply_sensor_terms(rows, model) -> list:
    """The rows with the transmissibility sensors' gain and delay applied (see the module docstring);
    only rows harmonic balance answered (``method`` "hbm": a time-domain row has them already)."""
    if not getattr(model, "has_sensor_terms", False):
        return rows
    gain = model.sensor_gain_ratio
    g_in, g_out = model.input_sensor.gain, model.output_sensor.gain
    terms = model.sensor_terms()
    out = []
    for row in rows:
        if row.get("method") != "hbm":
            out.append(row)
            continue
        row = dict(row)
        f = row["frequency_hz"]
        factor = model.sensor_factor(2.0 * math.pi * f)
        row["transmissibility_db"] = {k: v + 20.0 * math.log10(gain) for k, v in row["transmissibility_db"].items()}
        row["phase_deg"] = _wrap_deg(row["phase_deg"] + math.degrees(math.atan2(factor.imag, factor.real)))
        input_key, output_key = row_first_harmonic_keys(row)
        row[input_key] = row[input_key] * g_in
        row[output_key] = row[output_key] * g_out
        comps = []
        for c in row.get("components") or []:
            c = dict(c)
            k = model.output_sensor.frequency_factor(2.0 * math.pi * c["frequency_hz"])
            c["amplitude"] = c["amplitude"] * abs(k)
            c["phase_rad"] = _wrap_rad(c["phase_rad"] + math.atan2(k.imag, k.real))
            comps.append(c)
        row["components"] = comps
        row["sensor_terms"] = terms
        out.append(row)
    return out


def apply_sensor_terms_to_curves(curves, model) -> list:
    """``rows.branch_curves`` with the sensors' gain applied to the transmissibilities (dB)."""
    if not getattr(model, "has_sensor_terms", False):
        return curves
    shift = 20.0 * math.log10(model.sensor_gain_ratio)
    out = []
    for c in curves:
        c = dict(c)
        c["transmissibility_db"] = {k: [v + shift for v in vals] for k, vals in c["transmissibility_db"].items()}
        out.append(c)
    return out


def _wrap_deg(phase):
    return phase - 360.0 * math.ceil((phase - 180.0) / 360.0)


def _wrap_rad(phase):
    return phase - 2.0 * math.pi * math.ceil((phase - math.pi) / (2.0 * math.pi))


def hbm_sweep_rows(model, freqs_hz: Sequence[float], amplitude_m: float, direction: str = "up", n_harmonics: int = 9,
                   settings: RowSettings = RowSettings(), time_domain_fallback: bool = True, stepped: bool = True,
                   **options) -> SweepRows:
    """Rows of an up / down / both sweep by harmonic balance (see the module docstring).  Rows HB
    cannot answer (node snaps, seat contact, lift-off, no stable periodic orbit) come from the Drake
    stepped sine of the same rig at that frequency when ``time_domain_fallback`` and the model is a
    NetworkModel (a RigModel is made into one).

    With ``stepped`` (the default) the sweep is first answered as a stepped sine would be, one Newton
    solve and one monodromy per row, switching onto the period-2 orbit or jumping where the followed one
    loses stability (:func:`~qzs_drake.analyses.hbm.stepping.stepped_sweep_rows`: about the cost of the
    bare solve); where that cannot answer every row (no stable periodic orbit, a time-domain row) the
    rows come from the continued branches (:func:`hbm_sweep`), as with ``stepped=False``.

    Parameters
    ----------
    model : RigModel or HB model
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
        Answer the rows HB cannot with the Drake stepped sine (NetworkModels only).
    stepped : bool
        Try the stepped harmonic-balance sweep first (above).
    **options
        For :func:`~qzs_drake.analyses.hbm.models.hb_model`: ``equilibrium``, ``excitation``
        ("hub"/"road", a quarter car), ``signal`` (the sensors' quantity).

    Returns
    -------
    SweepRows
        A list (:class:`~qzs_drake.analyses.sweep_rows.SweepRows`, with ``to_dataframe()`` and
        ``plot()``) of the rows of ``stepped_sine_sweep(...).as_dicts()`` (``frequency_hz``, ``direction``,
        ``transmissibility_db`` {"first_harmonic", "peak_to_peak", "rms"}, ...) plus
        ``stability``, ``branch_id``, ``largest_multiplier``, ``n_harmonics``, ``h_change_db``
        (and ``sensor_terms`` where a sensor's gain or delay was applied).

    Examples
    --------
    A linear isolator (k 1000 N/m, m 1 kg, c 2 N s/m): the rows' first-harmonic
    transmissibility is the closed form sqrt((k^2 + (c w)^2) / ((k - m w^2)^2 + (c w)^2)).

    >>> import numpy as np
    >>> from qzs_drake.elements.registry import make_element
    >>> from qzs_drake.params.model import isolator
    >>> rig = isolator("linear", 1.0, [make_element("linear_spring", "spring", ("mass", "base"),
    ...                                             stiffness_n_per_m=1000.0),
    ...                                make_element("viscous", "damper", ("mass", "base"), c_n_s_per_m=2.0)])
    >>> rows = hbm_sweep_rows(rig, [4.0, 5.0, 6.0], 1e-3, n_harmonics=3)
    >>> w = 2 * np.pi * np.array([r["frequency_hz"] for r in rows])
    >>> closed_db = 10 * np.log10((1000 ** 2 + (2 * w) ** 2) / ((1000 - w ** 2) ** 2 + (2 * w) ** 2))
    >>> got_db = [r["transmissibility_db"]["first_harmonic"] for r in rows]
    >>> bool(np.allclose(got_db, closed_db, atol=1e-6)), [r["stability"] for r in rows]
    (True, ['stable', 'stable', 'stable'])
    """
    if stepped:
        if direction not in DIRECTIONS:
            raise ValueError(f"direction: must be one of {DIRECTIONS}, got {direction!r}")
        freqs = check_frequencies(freqs_hz)
        if not (isinstance(amplitude_m, (int, float)) and math.isfinite(amplitude_m) and amplitude_m > 0):
            raise ValueError(f"amplitude_m: must be a finite number > 0 (m, 0-pk), got {amplitude_m!r}")
        hb = as_model(model, **options)
        fallback = _lazy(lambda: stepped_sine_fallback(hb, float(amplitude_m))) \
            if time_domain_fallback and isinstance(hb, NetworkModel) else None
        rows = stepped_sweep_rows(hb, freqs, float(amplitude_m), direction, n_harmonics, settings, fallback)
        if rows is not None:
            signal = getattr(hb, "output_signal", None)
            return SweepRows(apply_sensor_terms(rows, hb), amplitude_unit="m",
                             signal_unit=signal_unit_from_name(getattr(signal, "name", "")))
        model, options = hb, {}
    return hbm_sweep(model, freqs_hz, amplitude_m, direction, n_harmonics, settings, time_domain_fallback,
                     **options)[1]


def _lazy(make):
    """A time-domain fallback built on its first call (building the Drake rig costs ~0.5 s; most sweeps never
    call it)."""
    built = []

    def answer(*args):
        if not built:
            built.append(make())
        return built[0](*args)

    return answer


def hbm_sweep(model, freqs_hz: Sequence[float], amplitude_m: float, direction: str = "up", n_harmonics: int = 9,
              settings: RowSettings = RowSettings(), time_domain_fallback: bool = True, **options):
    """:func:`hbm_sweep_rows` and the frequency response it answered from: ``(fr, rows)``, ``fr`` the
    :class:`~qzs_drake.analyses.hbm.branches.FrequencyResponse` (None when harmonic balance found no
    periodic solution to start from and every row came from the time domain).  Every requested
    frequency has a row: a frequency no branch reaches is answered in the time domain (its row says
    why) when the fallback is on, else a :class:`~qzs_drake.errors.ComputationError` names it."""
    hb = as_model(model, **options)
    fallback = stepped_sine_fallback(hb, amplitude_m) if time_domain_fallback and isinstance(hb, NetworkModel) \
        else None
    signal = getattr(hb, "output_signal", None)
    units = {"amplitude_unit": "m", "signal_unit": signal_unit_from_name(getattr(signal, "name", ""))}
    try:
        fr = hbm_frequency_response(hb, freqs_hz, amplitude_m, n_harmonics)
    except NewtonFailure as exc:
        if fallback is None:
            raise
        return None, SweepRows(time_domain_rows(check_frequencies(freqs_hz), direction, fallback,
                                                f"harmonic balance found no periodic solution to start from ({exc}); "
                                                "answered in the time domain"), **units)
    rows = sweep_rows(fr, check_frequencies(freqs_hz), direction, settings, fallback)
    return fr, SweepRows(apply_sensor_terms(rows, hb), **units)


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
        rows.append(time_domain_row(row, reason))
    return rows


def hbm_transmissibility_curves(model, amplitude_mm: float, frequencies_hz: Sequence[float], direction: str = "both",
                                *, excitation: str = "hub", signal: str = "displacement", n_harmonics: int = 9) -> list:
    """The quarter car's ``transmissibility_curves`` (``qzs_drake.analyses.quarter_car_rig``) by harmonic
    balance: one ``TransmissibilityCurve`` per direction, RMS and first-harmonic ratios, ``periodic``
    as the stepped sine means it -- the drop-in for ``compare --method hbm``.

    Parameters
    ----------
    model : RigModel
        The car (``load_model("dmax")``: a ``qzs-quarter-car/1`` file or any quarter-car network).
    amplitude_mm : float
        Hub (or road) amplitude, mm (0-pk).
    frequencies_hz : sequence of float
        Sweep frequencies, Hz.
    direction : {"up", "down", "both"}
    excitation : {"hub", "road"}
        Hub-driven (seed 001 Sec. 6, the tyre dropped) or road-driven.
    signal : {"displacement", "acceleration"}
        Chassis over wheel displacement (seed 001's transmissibility) or acceleration.
    n_harmonics : int
        H, harmonics of the forcing frequency.

    Returns
    -------
    list of TransmissibilityCurve
        One per direction swept, frequencies ascending.
    """
    rows = hbm_sweep_rows(model, frequencies_hz, amplitude_mm * 1e-3, direction, n_harmonics,
                          excitation=excitation, signal=signal)
    curves = []
    for way in ("up", "down"):
        rs = sorted((r for r in rows if r["direction"] == way), key=lambda r: r["frequency_hz"])
        if not rs:
            continue
        curves.append(TransmissibilityCurve(
            model.name, float(amplitude_mm), way, np.array([r["frequency_hz"] for r in rs]),
            np.array([10.0 ** (r["transmissibility_db"]["rms"] / 20.0) for r in rs]),
            np.array([10.0 ** (r["transmissibility_db"]["first_harmonic"] / 20.0) for r in rs]),
            np.array([r["periodic_at_forcing_period"] for r in rs])))
    return curves
