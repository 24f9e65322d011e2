"""The quarter-car comparison's results, typed: per model what each task computed, the summary
table, and the result as data (``to_dataframe``), text (``format_table``) and plots.

:func:`qzs_drake.analyses.quarter_car_comparison.compare_models` returns a
:class:`ComparisonResult`; ``python -m qzs_drake.compare`` writes its :meth:`~ComparisonResult.to_json_dict`
(the command's JSON), prints :func:`format_table` and saves its plots.

* :class:`StaticRun`, :class:`SweepRun`, :class:`RoadRun`, :class:`BumpRun`: one task's result
  (typed: ``StaticCharacteristics``, ``LinearModes``, ``TransmissibilityCurve``, ``RideMetrics``),
  each with ``as_dict()``, the plain-data form (``run_comparison``'s, the plots' input);
* :class:`ModelRuns`: every task of one model;
* :class:`ModelSummary`: one model's row of the JSON table (its fields in the JSON's order).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields

import numpy as np

from qzs_drake.analyses.documents import model_block
from qzs_drake.analyses.road_realisations import metric_intervals
from qzs_drake.json_data import json_ready
from qzs_drake.plotting.figures import pyplot_axes
from qzs_drake.plotting.marks import causes_footnote, warning_causes
from qzs_drake.plotting.ride import (NO_STOPS_LABEL, WARNING_MARK, plot_transmissibility,  # noqa: F401  (re-exported)
                                     warning_mark)

#: the ``format`` of the document ``python -m qzs_drake.compare --json`` writes (compare-result.schema.json)
FORMAT = "qzs-compare/1"


# ------------------------------------------------------------------ task results
@dataclass(frozen=True)
class StaticRun:
    """Statics and linear modes of one model (``ride_metrics.static_characteristics``, ``linear_modes``)."""

    characteristics: object  # StaticCharacteristics
    linear: object  # LinearModes

    def as_dict(self) -> dict:
        sc, lm = self.characteristics, self.linear
        return {"static": {k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in sc.__dict__.items()},
                "linear_frequencies_hz": lm.undamped_frequencies_hz,
                "modes": [m.__dict__ for m in lm.modes]}


@dataclass(frozen=True)
class SweepRun:
    """The transmissibility sweep of one model at one amplitude: one curve per direction."""

    curves: tuple  # TransmissibilityCurve (qzs_drake.analyses.quarter_car_rig)
    resonance: dict  # quarter_car_rig.resonance: {"frequency_hz", "peak", "direction"}

    def as_dict(self) -> dict:
        return {"curves": [c.as_dict() for c in self.curves], "resonance": self.resonance}


@dataclass(frozen=True)
class RoadRun:
    """One road: its metrics (with several realisations, their means:
    ``qzs_drake.analyses.road_realisations.mean_ride_metrics``), a decimated time history of the
    first realisation (lists, SI), and each realisation's metrics with its road seed (issue 19)."""

    metrics: object  # RideMetrics
    history: dict  # t_s, road_m, a_s_m_s2, a_u_m_s2, travel_m, z_s_m
    realisations: tuple = ()  # RideMetrics per realisation ((): the one run is ``metrics``)
    seeds: tuple = ()  # the road seed of each realisation

    def as_dict(self) -> dict:
        out = {"metrics": self.metrics.as_dict(), "history": self.history}
        if self.realisations:
            out["seeds"] = list(self.seeds)
            out["intervals"] = metric_intervals(self.realisations)
        return out


@dataclass(frozen=True)
class BumpRun:
    """The bump run: metrics over the bump window, whether the car came back to rest where it started."""

    metrics: object  # RideMetrics
    returns_to_equilibrium: bool
    final_travel_mm: float
    other_stable_equilibria_mm: list
    history: dict

    def as_dict(self) -> dict:
        return {"metrics": self.metrics.as_dict(), "returns_to_equilibrium": self.returns_to_equilibrium,
                "final_travel_mm": self.final_travel_mm, "other_stable_equilibria_mm": self.other_stable_equilibria_mm,
                "history": self.history}


@dataclass
class ModelRuns:
    """Every task's result for one model (dicts keyed as the settings name them, in completion order)."""

    static: StaticRun | None = None
    sweep: dict = field(default_factory=dict)  # amplitude_mm -> SweepRun
    road: dict = field(default_factory=dict)  # road key -> RoadRun
    bump: BumpRun | None = None

    def as_dict(self) -> dict:
        """The plain-data form (``run_comparison``'s per-model dict, the plots' input)."""
        out = {"sweep": {a: s.as_dict() for a, s in self.sweep.items()},
               "road": {k: r.as_dict() for k, r in self.road.items()}}
        if self.static is not None:
            out["static"] = self.static.as_dict()
        if self.bump is not None:
            out["bump"] = self.bump.as_dict()
        return out


# ----------------------------------------------------------------- summary table
@dataclass(frozen=True)
class ModelSummary:
    """One model's row of the comparison table (``python -m qzs_drake.compare --json``'s
    ``models.<name>``); units in the names, fields in the JSON's order."""

    equilibrium_stiffness_n_per_mm: float
    linear_frequencies_hz: list
    resonance: dict  # amplitude text ("5") -> quarter_car_rig.resonance (frequency_hz None: no peak, see note)
    road_attenuation: dict  # road key -> a_rms chassis / a_rms wheel
    bump_attenuation: float | None
    returns_to_equilibrium_after_bump: bool | None
    comfort_wk_rms_m_s2: float | None
    comfort_class: str | None
    suspension_travel_rms_mm: float | None
    tyre_load_rms_n: float | None
    primary_road: str | None
    source: str | None
    suspension_type: str
    equilibrium_strut_stiffness_n_per_mm: float
    minimum_strut_stiffness_n_per_mm: float
    qzs_band_wheel_travel_mm: list | None
    other_stable_equilibria_wheel_travel_mm: list
    bump: dict | None
    roads: dict  # road key -> RideMetrics.as_dict()
    transmissibility: list  # TransmissibilityCurve.as_dict() of every amplitude
    warnings: list
    wheel_travel_limit_mm: float | None = None  # +/- travel to the stops (the stroke), mm
    end_stops: bool | None = None  # whether the model has end stops
    dynamic_tyre_load_ratio: float | None = None  # primary road: r.m.s. dynamic tyre load / static tyre load
    suspension_travel_max_mm: float | None = None  # primary road: largest |travel| from static (working space)
    road_intervals: dict | None = None  # road key -> metric -> {mean, ci95_low, ci95_high, n, values} (seeds)

    def to_json_dict(self) -> dict:
        out = {f.name: getattr(self, f.name) for f in fields(self)}
        out["marks"] = model_marks(out)
        return out


def _amplitude_key(a) -> str:
    return f"{float(a):g}"


def _resonance_point_warnings(model: dict, amplitude: str) -> list:
    """The warnings of the sweep point that gives the resonance at ``amplitude`` (the point nearest
    the interpolated peak, on the peak's direction)."""
    res = (model.get("resonance") or {}).get(amplitude)
    if not res or res.get("frequency_hz") is None:  # no peak: the note says why (issue 19)
        return []
    for c in model.get("transmissibility") or []:
        if _amplitude_key(c["amplitude_mm"]) == _amplitude_key(amplitude) and c["direction"] == res["direction"]:
            warnings = c.get("warnings") or []
            if warnings:
                i = min(range(len(c["frequency_hz"])), key=lambda k: abs(c["frequency_hz"][k] - res["frequency_hz"]))
                return list(warnings[i])
    return []


def model_marks(model: dict) -> dict:
    """Why each part of one model's row left the model's range: ``{subject: [cause, ...]}``
    (:func:`qzs_drake.plotting.marks.warning_causes`; only subjects with a cause), subjects
    ``"resonance <a> mm"`` (the sweep point the resonance comes from), ``"sweep <a> mm"`` (any
    point of the sweep), ``"road <key>"``, ``"bump"`` and ``"statics"``; ``model``: the row
    (:class:`ModelSummary`'s JSON form, or a hand-written one with its ``warnings``)."""
    warnings = list(model.get("warnings") or [])
    marks = {}

    def put(subject, texts):
        causes = warning_causes(texts)
        if causes:
            marks[subject] = causes

    for a in sorted(model.get("resonance") or {}, key=float):
        put(f"resonance {a} mm", _resonance_point_warnings(model, a))
    amplitudes = {_amplitude_key(c["amplitude_mm"]) for c in model.get("transmissibility") or []}
    for a in sorted(amplitudes | set(model.get("resonance") or {}), key=float):
        put(f"sweep {a} mm", [w for w in warnings if w.startswith(f"sweep at {a} mm")]
            + [w for c in model.get("transmissibility") or [] if _amplitude_key(c["amplitude_mm"]) == a
               for ws in c.get("warnings") or [] for w in ws])
    for k in list(model.get("road_attenuation") or {}) + list(model.get("roads") or {}):
        if f"road {k}" not in marks:
            put(f"road {k}", [w for w in warnings if w.startswith(f"road {k}:")])
    put("bump", [w for w in warnings if w.startswith("bump")])
    put("statics", [w for w in warnings if w.startswith("static sag")])
    return marks


jsonable = json_ready  # plain JSON data (qzs_drake.json_data)


SUMMARY_COLUMNS = ("equilibrium_stiffness_n_per_mm", "equilibrium_strut_stiffness_n_per_mm",
                   "minimum_strut_stiffness_n_per_mm", "bump_attenuation", "returns_to_equilibrium_after_bump",
                   "comfort_wk_rms_m_s2", "comfort_class", "suspension_travel_rms_mm", "tyre_load_rms_n",
                   "primary_road", "suspension_type", "source", "linear_frequencies_hz",
                   "other_stable_equilibria_wheel_travel_mm", "warnings", "wheel_travel_limit_mm", "end_stops",
                   "dynamic_tyre_load_ratio", "suspension_travel_max_mm")


def _summary_records(models: dict) -> list:
    out = []
    for name, s in models.items():
        band = s["qzs_band_wheel_travel_mm"]
        row = {"model": name, **{c: s[c] for c in SUMMARY_COLUMNS}}
        row["qzs_band_low_wheel_travel_mm"] = None if band is None else band[0]
        row["qzs_band_high_wheel_travel_mm"] = None if band is None else band[1]
        out.append(row)
    return out


def _transmissibility_records(models: dict) -> list:
    out = []
    for name, s in models.items():
        for c in s["transmissibility"]:
            for i, f in enumerate(c["frequency_hz"]):
                out.append({"model": name, "amplitude_mm": c["amplitude_mm"], "direction": c["direction"],
                            "frequency_hz": f,
                            "rms_ratio": c["rms_ratio"][i], "first_harmonic_ratio": c["first_harmonic_ratio"][i],
                            "periodic": c["periodic"][i], "warnings": list(c["warnings"][i]),
                            "travel_mm": (c.get("travel_mm") or [None] * len(c["frequency_hz"]))[i]})
    return out


def _resonance_records(models: dict) -> list:
    return [{"model": name, "amplitude_mm": float(a), **r} for name, s in models.items()
            for a, r in s["resonance"].items()]


def _road_records(models: dict) -> list:
    out = []
    for name, s in models.items():
        for key, m in s["roads"].items():
            start, end = m["window_s"]
            out.append({"model": name, "road": key, **{k: v for k, v in m.items() if k != "window_s"},
                        "window_start_s": start, "window_end_s": end})
    return out


# ComparisonResult.to_dataframe(table): each table's rows, from the JSON document's "models"
TABLES = {"summary": _summary_records, "transmissibility": _transmissibility_records,
          "resonance": _resonance_records, "roads": _road_records}


@dataclass(frozen=True)
class ComparisonResult:
    """The quarter-car comparison: the models, the settings, every task's result and the table.

    ``runs[model]``: :class:`ModelRuns`; ``summaries[model]``: :class:`ModelSummary`;
    ``settings_summary``: the JSON's ``settings`` object; ``wall_time_s``: the whole run.
    """

    models: dict  # name -> RigModel (the quarter car)
    settings: object  # quarter_car_comparison.Settings
    runs: dict  # name -> ModelRuns
    summaries: dict  # name -> ModelSummary
    settings_summary: dict
    wall_time_s: float = float("nan")

    def raw(self) -> dict:
        """Every task's result as plain data, ``{model: {"static", "sweep": {amplitude_mm: ..},
        "road": {key: ..}, "bump"}}`` (``run_comparison``'s form; the plots' input)."""
        return {k: r.as_dict() for k, r in self.runs.items()}

    def to_json_dict(self) -> dict:
        """The document ``python -m qzs_drake.compare --json`` writes (``compare-result.schema.json``):
        ``format``, per model its row with its ``model`` block
        (:func:`qzs_drake.analyses.documents.model_block`) and its ``marks``, and the settings."""
        models = {}
        for k, s in self.summaries.items():
            row = s.to_json_dict()
            models[k] = {"model": model_block(self.models[k]) if k in self.models else None, **row}
        return jsonable({"format": FORMAT, "models": models, "settings": self.settings_summary})

    def to_dataframe(self, table: str = "summary"):
        """A tidy ``pandas.DataFrame`` of one of the result's tables (``TABLES``), units in the
        column names, values those of :meth:`to_json_dict`:

        * ``"summary"``: one row per model (``model``, ``equilibrium_stiffness_n_per_mm``,
          ``comfort_wk_rms_m_s2``, ``qzs_band_low_wheel_travel_mm`` ..., ``warnings``);
        * ``"transmissibility"``: one row per model, amplitude, direction and frequency
          (``amplitude_mm``, ``direction``, ``frequency_hz``, ``rms_ratio``, ``first_harmonic_ratio``,
          ``periodic``, ``warnings``);
        * ``"resonance"``: one row per model and amplitude (``frequency_hz``, ``peak``, ``direction``);
        * ``"roads"``: one row per model and road (the ride metrics, ``window_start_s``, ``window_end_s``).

        Returns
        -------
        pandas.DataFrame
        """
        import pandas as pd

        if table not in TABLES:
            raise ValueError(f"table: one of {', '.join(TABLES)}, got {table!r}")
        return pd.DataFrame.from_records(TABLES[table](self.to_json_dict()["models"]))

    def plot(self, ax=None, amplitude_mm: float | None = None):
        """Transmissibility against frequency of every model at one amplitude (default the first
        swept) (:func:`qzs_drake.plotting.ride.plot_transmissibility`) on ``ax`` (pyplot's current Axes
        if None); returns the Axes drawn on."""
        swept = [a for a in self.settings.amplitudes_mm if any(a in r.sweep for r in self.runs.values())]
        if not swept:
            raise ValueError("plot: this comparison ran no sweep (settings.sweep is False)")
        a = swept[0] if amplitude_mm is None else float(amplitude_mm)
        ax = pyplot_axes() if ax is None else ax
        return plot_transmissibility(list(self.models), self.raw(), a, self.settings.excitation, ax=ax,
                                     marks={k: warning_mark(self, k, f"sweep {a:g} mm") for k in self.models})


# ------------------------------------------------------------------- as text
OUT_OF_RANGE_MARK = " (!)"


def _cell(v, fmt="{:.3f}"):
    if v is None:
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "NO"
    if isinstance(v, float) and math.isnan(v):
        return "nan"
    return fmt.format(v)


def resonance_out_of_range(model: dict, amplitude: str) -> bool:
    """True when the sweep point that gives the resonance at ``amplitude`` carries warnings."""
    return bool(_resonance_point_warnings(model, amplitude))


def _marks_of(model: dict) -> dict:
    return model["marks"] if "marks" in model else model_marks(model)


def marked(text: str, causes) -> str:
    """A table cell with the mark of ``causes`` (``"0.130 (!) tyre lift-off"``), or the cell as it is."""
    return f"{text}{OUT_OF_RANGE_MARK} {', '.join(causes)}" if causes else text


def _iso_cell(m: dict) -> str:
    """ISO 2631-1 clause 6.3 on the primary road: VDV / MTVV / crest factor."""
    r = (m.get("roads") or {}).get(m.get("primary_road") or "")
    if not r:
        return "-"
    road = m.get("primary_road")
    return " / ".join(road_cell(m, road, k, r[k], fmt) for k, fmt in (
        ("comfort_vdv_m_s1_75", "{:.2f}"), ("comfort_mtvv_m_s2", "{:.2f}"), ("comfort_crest_factor", "{:.1f}")))


def _interval(m: dict, road, metric: str):
    """The metric's interval on ``road`` when it has two realisations or more, else None."""
    iv = ((m.get("road_intervals") or {}).get(road or "") or {}).get(metric)
    return iv if iv and iv["n"] >= 2 else None


def road_cell(m: dict, road, metric: str, value, fmt: str = "{:.3f}") -> str:
    """A road metric as the table shows it: the mean, "± half-width" of its 95 % interval over
    the road's realisations when there are two or more (issue 19)."""
    if value is None:
        return "-"
    iv = _interval(m, road, metric)
    if iv is None:
        return fmt.format(value)
    return f"{fmt.format(value)} ± {fmt.format((iv['ci95_high'] - iv['ci95_low']) / 2)}"


def resonance_cell(res: dict) -> str:
    """A resonance as the table shows it: "f / peak direction", or why there is none ("no peak in
    0.1-15 Hz ..."), with the note (the sweep's edge, stop contact) after a semicolon (issue 19)."""
    if res.get("frequency_hz") is None:
        return res.get("note") or "no peak"
    text = "{:.3f} / {:.3f} {}".format(res["frequency_hz"], res["peak"], res["direction"])
    return f"{text}; {res['note']}" if res.get("note") else text


def stroke_cell(res: dict, limit_mm) -> str:
    """The wheel travel a sweep used, "-a .. +b of +/-L" (mm from static, compression +)."""
    used = res.get("travel_used_mm")
    if not used:
        return "-"
    text = f"{used[0]:+.1f} .. {used[1]:+.1f}"
    return text if limit_mm is None else f"{text} of +/-{limit_mm:.0f}"


def format_table(table) -> str:
    """The comparison as a text table; ``table``: a :class:`ComparisonResult` or its JSON document.

    A number from a run that left the model's range carries ``(!)`` and the causes
    (:func:`model_marks`: tyre lift-off, stop contact, ...), and a footnote says what each cause
    means: the resonance (its sweep point), each road's attenuation, the bump's, and comfort,
    travel and tyre load (of the primary road)."""
    if isinstance(table, ComparisonResult):
        table = table.to_json_dict()
    models = table["models"]
    names = list(models)
    rows = [("", names)]
    used = []

    def row(label, fn):
        rows.append((label, [fn(models[n]) for n in names]))

    def mark(m, subject, text):
        causes = _marks_of(m).get(subject, [])
        used.extend(c for c in causes if c not in used)
        return marked(text, causes)

    row("equilibrium stiffness, wheel (N/mm)", lambda m: _cell(m["equilibrium_stiffness_n_per_mm"]))
    row("  at the strut (N/mm)", lambda m: _cell(m["equilibrium_strut_stiffness_n_per_mm"]))
    row("  strut minimum (N/mm)", lambda m: _cell(m["minimum_strut_stiffness_n_per_mm"]))
    row("QZS band, wheel travel (mm)", lambda m: "-" if m["qzs_band_wheel_travel_mm"] is None else
        "{:+.1f} .. {:+.1f}".format(*m["qzs_band_wheel_travel_mm"]))
    row("other stable equilibria (mm)", lambda m: ", ".join(f"{x:+.1f}" for x in
                                                            m["other_stable_equilibria_wheel_travel_mm"]) or "-")
    row("linearised frequencies (Hz)", lambda m: ", ".join(_cell(f, "{:.3f}") for f in m["linear_frequencies_hz"]))
    amps = sorted({a for m in models.values() for a in m["resonance"]}, key=float)
    for a in amps:
        row(f"resonance @{a} mm: f (Hz) / peak", lambda m, a=a: "-" if a not in m["resonance"] else mark(
            m, f"resonance {a} mm", resonance_cell(m["resonance"][a])))
        row(f"  stroke used @{a} mm (mm)", lambda m, a=a: "-" if a not in m["resonance"] else
            stroke_cell(m["resonance"][a], m.get("wheel_travel_limit_mm")))
    roads = [k for m in models.values() for k in m["road_attenuation"]]
    for k in dict.fromkeys(roads):
        row(f"attenuation {k}", lambda m, k=k: "-" if m["road_attenuation"].get(k) is None else
            mark(m, f"road {k}", road_cell(m, k, "attenuation", m["road_attenuation"][k])))
    row("bump attenuation", lambda m: "-" if m["bump_attenuation"] is None else
        mark(m, "bump", _cell(m["bump_attenuation"])))
    row("returns to equilibrium after bump", lambda m: _cell(m["returns_to_equilibrium_after_bump"]))
    row("  final travel after bump (mm)", lambda m: _cell(None if m["bump"] is None else m["bump"]["final_travel_mm"],
                                                           "{:+.2f}"))

    def primary(m, text):
        return text if text == "-" or not m.get("primary_road") else mark(m, f"road {m['primary_road']}", text)

    def on_primary(metric, fmt="{:.3f}"):
        return lambda m: primary(m, road_cell(m, m.get("primary_road"), metric, m.get(metric), fmt))

    row("comfort Wk rms (m/s^2)", on_primary("comfort_wk_rms_m_s2"))
    row("  ISO 2631-1 class", lambda m: m["comfort_class"] or "-")
    row("suspension travel rms (mm)", on_primary("suspension_travel_rms_mm", "{:.1f}"))
    row("tyre load rms (N)", on_primary("tyre_load_rms_n", "{:.0f}"))
    row("  / static tyre load", on_primary("dynamic_tyre_load_ratio"))
    row("working space, max travel (mm)", lambda m: primary(m, "-" if m.get("suspension_travel_max_mm") is None else
                                                              road_cell(m, m.get("primary_road"),
                                                                        "suspension_travel_max_mm",
                                                                        m["suspension_travel_max_mm"], "{:.1f}")
                                                              + f" of +/-{m.get('wheel_travel_limit_mm') or 0:.0f}"))
    row("comfort VDV (m/s^1.75) / MTVV (m/s^2) / crest", lambda m: primary(m, _iso_cell(m)))
    w0 = max(len(r[0]) for r in rows)
    widths = [max(len(str(r[1][i])) for r in rows) for i in range(len(names))]
    lines = []
    for j, (label, cells) in enumerate(rows):
        lines.append(label.ljust(w0) + "  " + "  ".join(str(c).rjust(w) for c, w in zip(cells, widths)))
        if j == 0:
            lines.append("-" * len(lines[0]))
    if used:
        lines.append(causes_footnote(used, OUT_OF_RANGE_MARK))
    primary = next((m["primary_road"] for m in models.values() if m["primary_road"]), None)
    if primary:
        lines.append(f"(comfort, travel and tyre load on {primary}; attenuation = a_rms chassis / a_rms wheel)")
    n = max((iv["n"] for m in models.values() for r in (m.get("road_intervals") or {}).values()
             for iv in r.values()), default=1)
    if n >= 2:
        lines.append(f"(road rows: mean ± half-width of the 95 % Student-t interval over {n} random-phase "
                     f"realisations of each road)")
    if any(n.endswith(NO_STOPS_LABEL) for n in names):
        lines.append("(no stops): the model without its end stops, seed 001's setting (its Fig. 24 mentions none); "
                     "the others have their stops (the real car); stroke used: wheel travel from static against "
                     "the +/- travel to the stops")
    return "\n".join(lines)
