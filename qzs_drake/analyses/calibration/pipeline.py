"""The calibration loop: read, simulate the declared model, trace, select, refit, report.

``calibrate(MEASUREMENT_DIR, OUT_DIR)`` is what ``python -m qzs_drake.calibrate`` runs:

1. read and validate the measurement (measurement.read_measurement; nothing is written
   if it is refused);
2. simulate the declared model (meta.json as written) driven by the measured base
   motion, every run in parallel (model.Predictor): ``error_before``;
   The record's sensor part (mains lines, drift: noise_model) is taken out of the
   target and the base input; the floor is the broadband noise;
3. static test, if any, with or without runs, for a stack or a linear spring: fit the
   static model along the measured path (static_fit.fit_static); for a stack what it
   settles (geometry, edge friction, bottoming) is carried into the dynamic model;
4. trace the residual (residuals: restoring-force surface, signature regression,
   describing functions, cross-channel phase) and choose effects by forward selection
   with held-out runs and a noise-level threshold (selection.forward_selection), each
   refit with the simulation in the loop (refit.OutputErrorCost);
5. write report.json, the final and the declared model's predictions (runs and static
   test), model.json (a ``qzs-model/1`` document, qzs_drake.params.model_file.model_document,
   with the calibration's provenance: ``load_model`` reads it, and so sweep, frf,
   linearize and study) and the plots, atomically (report.write_atomically).

The model is the one model of the rig (a :class:`~qzs_drake.params.model.RigModel`, see
docs/one_model.md): meta.json's declared isolator (measurement.declared_model), to which
the selection adds elements (effects/: each names its element) and whose parameters it
refits.
"""

from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from qzs_drake.analyses.calibration import report as rep
from qzs_drake.analyses.calibration.effects import (ADDED_NAMES, VOCABULARY, Candidate, candidates_for,
                                                    cone_height_candidate, coulomb_candidate, edge_friction_candidate,
                                                    effect_of, element_value, evidence_text, mismatch_candidate,
                                                    modulus_candidate, report_parameters)
from qzs_drake.analyses.calibration.effects.base import shared_velocity_scale_m_s
from qzs_drake.analyses.calibration.data_quality import DataQualityWarning, suspect_runs
from qzs_drake.analyses.calibration.errors import run_error, summary
from qzs_drake.analyses.calibration.measurement import Measurement, MeasurementError, read_measurement
from qzs_drake.analyses.calibration.model_forces import (check_calibratable, sensor_delay_s, stack_of,
                                                         static_deflection_m, tangent_stiffness_n_per_m)
from qzs_drake.analyses.calibration.harmonic_cost import (HarmonicCost, TimeDomainFallback, block_observations,
                                                          observations_from_runs)
from qzs_drake.analyses.calibration.physics_checks import first_harmonics
from qzs_drake.analyses.calibration.pool import Predictor
from qzs_drake.analyses.calibration.run_input import prepare_runs
from qzs_drake.analyses.calibration.refit import OutputErrorCost
from qzs_drake.analyses.calibration.result import CalibrationResult as _ReportResult
from qzs_drake.analyses.calibration.residuals import (EquationError, cycles_from_inputs, damping_law_fit,
                                                      describing_functions, phase_delay, signature_regression,
                                                      time_block_cycles)
from qzs_drake.analyses.calibration.selection import (REFIT_RUN_IN_S, REFIT_WINDOW_S, forward_selection,
                                                      refit_and_score)
from qzs_drake.analyses.calibration.refit import correlation_matrix
from qzs_drake.analyses.calibration.simulation import DEFAULT_ACCURACY, SimulationError
from qzs_drake.analyses.calibration.static_fit import fit_static
from qzs_drake.analyses.calibration.static_split import hysteresis_split
from qzs_drake.analyses.calibration.validation import validation_table
from qzs_drake.params.model_file import model_document

UNEXPLAINED_RATIO = 1.5  # a run's NRMSE above this many noise floors is reported as unexplained


def declared_spec(m: Measurement):
    """The nominal model, meta.json as written (a RigModel; InputError, naming the element,
    for one the calibration cannot evaluate)."""
    check_calibratable(m.model)
    return m.model


def spec_summary(model, declared_velocity_scale_m_s: float = 1e-3) -> dict:
    """The report's ``model_before`` / ``model_after``: the isolator's parameters by the keys of
    the report (mass, c, mu, w, c2, delay, v_s; the stack or k), read from its elements."""
    mg = model.mass_kg * model.gravity_m_s2
    out = {"mass_kg": model.mass_kg, "gravity_m_s2": model.gravity_m_s2,
           "c_n_s_per_mm": element_value(model, "damper", "c_n_s_per_m") * 1e-3,
           "mu": element_value(model, "friction", "friction_force_n") / mg,
           "edge_friction_w": element_value(model, "edge_friction", "friction_coefficient"),
           "c2_n_s2_per_m2": element_value(model, "quadratic_damping", "c2_n_s2_per_m2"),
           "delay_ms": sensor_delay_s(model) * 1e3,
           "velocity_scale_mm_s": shared_velocity_scale_m_s(model, declared_velocity_scale_m_s) * 1e3}
    stack = stack_of(model)
    if stack is not None:
        out["stack"] = [{"outer_diameter_mm": d.outer_diameter_m * 1e3, "inner_diameter_mm": d.inner_diameter_m * 1e3,
                         "thickness_mm": d.thickness_m * 1e3, "cone_height_mm": d.cone_height_m * 1e3,
                         "youngs_modulus_gpa": d.youngs_modulus_pa * 1e-9, "poisson_ratio": d.poisson_ratio,
                         "force_form": d.force_form} for d in stack.disks]
        try:
            D = static_deflection_m(model)
            out["static_deflection_mm"] = D * 1e3
            out["tangent_stiffness_n_per_mm"] = tangent_stiffness_n_per_m(model, D) * 1e-3
        except ValueError:
            pass
    else:
        out["k_n_per_mm"] = element_value(model, "spring", "stiffness_n_per_m") * 1e-3
    return out


@dataclass
class CalibrationResult(_ReportResult):  # the report as a mapping, to_dataframe, plot (result.py)
    report: dict
    measurement: Measurement
    spec_before: object  # the declared RigModel
    spec_after: object  # the calibrated RigModel
    predictions_before: list = field(default_factory=list)  # file units, at the record's times
    predictions_after: list = field(default_factory=list)
    static: object = None
    selection: object = None
    equation_error: object = None
    run_inputs: list = field(default_factory=list)
    diagnostics: dict = field(default_factory=dict)
    observations: list = field(default_factory=list)  # each run's measured harmonics (harmonic_cost.Observation)
    harmonic_cost: object = None
    hb_predictions_before: list = field(default_factory=list)  # harmonic balance of each whole run
    hb_predictions_after: list = field(default_factory=list)
    hb_values_after: list = field(default_factory=list)  # file units
    validation_inputs: tuple = ()  # (HarmonicCost, CrossValidation, S declared, fit, held out per observation)
    static_before_n: object = None  # the static test's predictions (N) at the measured points
    static_after_n: object = None


class _Progress:
    def __init__(self, sink):
        self.t0 = time.perf_counter()
        self.sink = sink

    def __call__(self, msg):
        if self.sink is not None:
            self.sink(f"[{time.perf_counter() - self.t0:7.1f} s] {msg}")


def calibrate(measurement_dir, out_dir=None, jobs=None, progress=None, plots=True,
              accuracy: float = DEFAULT_ACCURACY) -> CalibrationResult:
    """Calibrate the measurement in ``measurement_dir``; write to ``out_dir`` (if given).

    ``progress``: a callable taking one line of text per step (e.g. ``print``), or None
    (silent, the default: the library never prints)."""
    say = _Progress(progress)
    m = read_measurement(measurement_dir)
    if out_dir is not None:
        rep.check_out_dir(out_dir, measurement_dir)
    say(f"read {m.root}: {len(m.runs)} run(s), {m.rig}, "
        f"{'static test, ' if m.static_test else ''}{m.runs[0].quantity + ' records' if m.runs else 'no runs'}")
    doubts = {f.text() for f in m.data_quality}
    for w in m.warnings:
        if w in doubts:  # the data's own doubts go to the caller's stderr even when quiet
            warnings.warn(w, DataQualityWarning, stacklevel=2)
        else:
            say(f"warning: {w}")
    spec0 = declared_spec(m)
    try:
        static_deflection_m(spec0)
    except ValueError as exc:
        raise MeasurementError(m.root / "meta.json", f"mass_kg: the declared stack cannot carry the declared "
                               f"mass: {exc}") from None
    result = CalibrationResult({}, m, spec0, spec0)
    static = None
    if m.static_test is not None:
        say(f"static test {m.static_test.file}: fitting the {'stack' if m.stack is not None else 'spring'}'s "
            "static model")
        stack = spec0.elements_by_name().get("stack") if m.stack is not None else None
        static = fit_static(m.static_test, stack, progress=say, linear_stiffness_n_per_m=m.linear_stiffness_n_per_m)
        result.static = static
    if m.runs:
        _dynamic(m, spec0, static, result, jobs, accuracy, say)
    if static is not None:
        # predictions as they will be written (the report's errors recompute from the files)
        result.static_before_n = rep.round_trip(static.model_force_n(static.baseline))
        result.static_after_n = rep.round_trip(static.model_force_n())
    result.report = _report(m, result, static, say)
    if out_dir is not None:
        rep.write_atomically(Path(out_dir), lambda tmp: _write(tmp, result, plots))
        say(f"wrote {out_dir}")
    return result


# ------------------------------------------------------------------ dynamics
def _dynamic(m, spec0, static, result, jobs, accuracy, say):
    run_inputs = prepare_runs(m.runs, m.sample_rate_hz)
    result.run_inputs = run_inputs
    ee = EquationError(cycles_from_inputs(run_inputs))
    result.equation_error = ee
    # the selection's held-out folds alternate runs; a single run is cut into blocks of time
    ee_select = ee if len(m.runs) > 1 else EquationError(time_block_cycles(m.runs[0], run_inputs[0]))
    # every steady-state run is its measured harmonics (harmonic_cost); a single run's blocks are its held-out data
    whole = observations_from_runs(m.runs, run_inputs, m.sample_rate_hz)
    fit_obs = whole
    if len(m.runs) == 1:
        fit_obs = block_observations(m.runs[0], run_inputs[0], 0, m.sample_rate_hz, whole[0].span[0]) or whole
    fallback = TimeDomainFallback(run_inputs, accuracy)
    hc = HarmonicCost(fit_obs, m.runs, run_inputs, fallback=fallback)
    result.observations = whole
    trimmed = [(o.file, float(o.time_s[0] - run_inputs[o.run_index].time_s[0])) for o in whole if o.span[0] > 0]
    if trimmed:
        say("start-up transients trimmed by the data: " + ", ".join(f"{f} (first {s:.3g} s)" for f, s in trimmed))
    say(f"frequency domain: {len(fit_obs)} observation(s) of {sum(o.lines for o in fit_obs)} measured lines "
        f"(harmonics k f{', f/2' if any(o.nu == 2 for o in fit_obs) else ''}), harmonic balance on the measured base")
    (S0, preds0), = hc.evaluate([spec0], strict=True)
    result.diagnostics["S_before"] = S0
    result.diagnostics["n_samples"] = hc.n_samples
    say(f"declared model: output error S = {S0:.6g} for N = {hc.n_samples} samples (noise floor S ~ N)")
    spec1, S1, preds1, fixed = spec0, S0, preds0, []
    include_geometry, include_edge = True, True
    if static is not None and m.stack is not None:
        # the static test settles the stack's structure; its parameters that matter in
        # the dynamics are refit with the simulation, and stay free in every later refit
        include_geometry = False
        spec1 = spec1.with_element(static.final.element("stack"))
        by_name = {c.name: c for c in static_dynamic_candidates(spec0, _typical_velocity(ee),
                                                                m.velocity_scale_m_s)}
        declared_mu = element_value(spec0, "friction", "friction_force_n") > 0
        for name in static.accepted:
            if name in by_name and not (name == "coulomb_friction" and declared_mu):
                fixed += list(by_name[name].params)
        if "spring_edge_friction" in static.accepted:  # the edge_friction element, at the static w
            spec1 = by_name["spring_edge_friction"].params[0].set(spec1, static.final.edge_friction)
        if "coulomb_friction" in static.accepted and not declared_mu:
            # the static test's constant friction force, as mu m g in the dynamic model
            spec1 = by_name["coulomb_friction"].params[0].set(
                spec1, static.final.friction_force_n / (spec0.mass_kg * spec0.gravity_m_s2))
        # friction in the disks shows in a static test of the stack: if it is not there (or is
        # in the model already), it is not a dynamic candidate
        include_edge = False
        if fixed:
            say(f"refitting the static test's {', '.join(p.key for p in fixed)} with the runs")
            res = refit_and_score(hc, hc, spec1, fixed, progress=say)
            spec1, S1, preds1 = res.spec, res.S, res.predictions
        elif static.accepted:
            (S1, preds1), = hc.evaluate([spec1], strict=True)
        if static.accepted:
            say(f"with the static test's findings ({', '.join(static.accepted)}): S = {S1:.6g}")
    v_typ = _typical_velocity(ee)
    candidates = candidates_for(spec0, m.damping_model, v_typ, include_geometry, include_edge,
                                m.velocity_scale_m_s)
    if static is not None and m.stack is not None:
        candidates = [c for c in candidates if c.name not in static.accepted]
    diag = _diagnostics(m, ee, spec1, preds0, candidates, ee_select)
    result.diagnostics.update(diag)
    say("tracing the residual: signature regression on the declared model's restoring-force residual")
    for r in diag["signature_regression"]:
        say(f"  {r['candidate']:22s} held-out share {r['held_out_share']:+.3f} coefficient {r['coefficient']:+.4g}")
    say("selecting effects (equation error with held-out runs; harmonic-balance refit; noise threshold; "
        "held-out runs)")
    if ee_select is not ee:
        say(f"one run: held-out data are blocks of time ({len(ee_select.cycles)} blocks in the equation error, "
            f"{len(fit_obs)} in the frequency domain)")
    sel = forward_selection(ee_select, hc, spec1, candidates, S1, preds1, fixed_params=fixed, progress=say)
    sel.offset = hc.offset
    result.selection = sel
    result.harmonic_cost = hc
    n_ee = len(ee_select.cycles)
    result.diagnostics["held_out"] = {
        "equation_error": (f"alternate runs ({n_ee} runs, 2 folds)" if ee_select is ee else
                           f"alternate blocks of time ({n_ee} blocks of whole periods, 2 folds)"),
        "simulation": sel.held_out}
    result.spec_after = sel.spec
    result.diagnostics["S_after"] = sel.S
    # validation on unseen runs: the chosen model's free parameters refit without each fold
    cv = sel.cross_validation
    S_fit = hc.observation_S(sel.predictions)
    S_held = None
    if cv is not None and cv.available:
        ho = cv.held_out(sel.spec, sel.params, sel.predictions)
        S_held = list(ho.S)
    result.validation_inputs = (hc, cv, hc.observation_S(preds0), S_fit, S_held)
    result.diagnostics["harmonic_balance_solves"] = hc.evaluations
    result.diagnostics["time_domain_fallbacks"] = hc.fallbacks
    # the Drake time domain checks the chosen model once, on the whole records, started on its
    # harmonic-balance orbit (no run-in: the simulation shows whether that orbit is the model's
    # steady state); the declared model's errors are its harmonic-balance orbit's (the report says so)
    whole_cost = hc if fit_obs is whole else HarmonicCost(whole, m.runs, run_inputs, fallback=fallback)
    hb_before = whole_cost.predict(spec0)
    hb_after = hb_before if sel.spec is spec0 else whole_cost.predict(sel.spec)
    result.hb_predictions_before, result.hb_predictions_after = hb_before, hb_after
    n = len(run_inputs)
    say(f"checking the chosen model in the Drake time domain on the whole records ({n} run(s), each started on "
        "its harmonic-balance orbit)")
    starts = [None if isinstance(p, SimulationError) else p.orbit_start(sel.spec) for p in hb_after]
    with Predictor(run_inputs, jobs=jobs, accuracy=accuracy) as predictor:
        td = predictor.predict_many([(sel.spec, i) for i in range(n)], starts=starts)
        result.diagnostics["simulations"] = predictor.simulations
        result.diagnostics["jobs"] = predictor.jobs
    failed = {m.runs[i].file: str(p) for i, p in enumerate(td) if isinstance(p, SimulationError)}
    if failed:
        say(f"the time domain failed on {', '.join(failed)}: their files hold the harmonic-balance prediction")
    result.diagnostics["time_domain_failed"] = failed
    td_values = _time_domain_values(td, hb_after, run_inputs)
    before_values = (td_values if sel.spec is spec0 else
                     _time_domain_values([SimulationError("not simulated")] * n, hb_before, run_inputs))
    result.diagnostics["predictions_before"] = "time_domain" if sel.spec is spec0 else "harmonic_balance"
    oe = OutputErrorCost(_NoPredictor(), m.runs, run_inputs)
    result.diagnostics["S_after_time_domain"] = float(np.sum(oe.residual([_Values(v) for v in td_values]) ** 2))
    result.predictions_after = [_to_file_units(v, r) for v, r in zip(td_values, m.runs)]
    result.predictions_before = [_to_file_units(v, r) for v, r in zip(before_values, m.runs)]
    result.hb_values_after = [None if isinstance(p, SimulationError) else _to_file_units(p.at(ri.time_s), r)
                              for p, ri, r in zip(hb_after, run_inputs, m.runs)]


def _time_domain_values(td, hb, run_inputs) -> list:
    """Each run's time-domain prediction (SI, on the whole record); where the simulation failed, the
    harmonic-balance orbit on the record's times; SimulationError when both failed."""
    out = []
    for p, h, ri in zip(td, hb, run_inputs):
        if not isinstance(p, SimulationError):
            out.append(np.asarray(p.values, dtype=float))
        elif not isinstance(h, SimulationError):
            out.append(h.at(ri.time_s))
        else:
            raise p
    return out


class _NoPredictor:
    simulations = 0


@dataclass
class _Values:
    values: np.ndarray


def _to_file_units(values, run) -> np.ndarray:
    """Model signal in the file's unit, as it will be written; displacements get the record's mean."""
    v = np.asarray(values, dtype=float) * run.output_scale
    if run.quantity == "displacement":
        v = v - v.mean() + float(np.mean(run.mass)) * run.output_scale
    return rep.round_trip(v)


def _diagnostics(m, ee, spec, preds_before, candidates, ee_select=None) -> dict:
    reg = signature_regression(ee if ee_select is None else ee_select, spec, candidates)
    rows = describing_functions(ee, spec)
    law = damping_law_fit(rows)
    freqs, dphi = [], []
    for f, measured, model in first_harmonics(m.runs, preds_before):
        freqs.append(f)
        dphi.append(math.remainder(float(np.angle(model)) - float(np.angle(measured)), 2 * math.pi))
    fit = phase_delay(freqs, dphi) if len(freqs) >= 2 else {"delay_s": 0.0, "intercept_rad": 0.0, "r2": 0.0}
    return {"signature_regression": [{k: v for k, v in r.items() if k != "signature"} for r in reg],
            "describing_functions": rows, "damping_law": law,
            "phase": {"frequency_hz": freqs, "phase_error_rad": dphi, "fit": fit}}


def _typical_velocity(ee) -> float:
    """Median over runs of the relative velocity amplitude (m/s) the harmonic fits give."""
    _, zd, _, _ = ee.states(0.0)
    return float(np.median(np.max(np.abs(zd), axis=1)))


def static_dynamic_candidates(model, velocity_scale_m_s, declared_velocity_scale_m_s: float = 1e-3):
    """The static test's candidates whose parameters also act in the dynamic model (its
    elements: the stack's disks, ``edge_friction``, ``friction``)."""
    keep = frozenset(e.name for e in model.elements)
    out = [cone_height_candidate(model), modulus_candidate(model),
           edge_friction_candidate(velocity_scale_m_s, declared_velocity_scale_m_s, keep),
           coulomb_candidate(velocity_scale_m_s, declared_velocity_scale_m_s, keep)]
    if len(stack_of(model).disks) > 1:
        out.append(mismatch_candidate(model))
    return out


# -------------------------------------------------------------------- report
def _errors(m, predictions):
    out = []
    for run, pred in zip(m.runs, predictions):
        s = run.output_scale
        out.append(run_error(run.file, run.time_s, run.base * s, run.mass * s, pred, run.frequency_hz, run.quantity))
    return out


def _report(m, result, static, say) -> dict:
    spec0, spec1 = result.spec_before, result.spec_after
    report = {"format": rep.REPORT_FORMAT, "measurement": m.name}
    diag = result.diagnostics
    if m.runs:
        before = _errors(m, result.predictions_before)
        after = _errors(m, result.predictions_after)
        report["error_before"] = summary(before)
    else:
        before, after = [], []
        report["error_before"] = summary([])
    refit, refit_elements, effects, not_added = {}, {}, [], []
    sel = result.selection
    accepted = [] if sel is None else sel.accepted
    if static is not None:
        dyn = ({c.name: c for c in static_dynamic_candidates(spec0, _typical_velocity(result.equation_error),
                                                              m.velocity_scale_m_s)}
               if (sel is not None and m.stack is not None) else {})
        for name in static.accepted:
            step = next(s for s in static.steps if s.candidate == name)
            if name in dyn:
                cand = dyn[name]
                keys = [p.key for p in cand.params]
                values = [p.get(spec1) for p in cand.params]
                note = "; ".join(f"{k} = {static.params_final[k]:.5g} from the static test alone"
                                 for k in keys if k in static.params_final)
                source = "static test + dynamic refit"
            else:
                keys = list(static.effect_keys.get(name, ()))
                values = [static.params_final[k] for k in keys]
                note, source = "", "static test"
            static_only_model = bool(m.runs) and m.stack is None  # not carried into the dynamic model
            element = _static_element(dyn.get(name), name, m)
            if step.kind == "refit":
                if not static_only_model:
                    refit.update(dict(zip(keys, values)))
                    if element is not None:
                        refit_elements.update({k: element for k in keys})
                continue
            entry = {"effect": name, "parameters": report_parameters(name, dict(zip(keys, values)), spec1, spec0),
                     "evidence": evidence_text(name, "relative", None, diag, static) + (f" ({note})" if note else ""),
                     "source": source, "element": element}
            if effect_of(dyn.get(name) or _named(name)).velocity_dependent:
                entry = {"effect": name, "acts_on": "relative", **{k: v for k, v in entry.items() if k != "effect"}}
            if static_only_model:
                entry["note"] = ("static test only: the dynamic model of a linear-spring rig does not take the static "
                                 "fit over (which static test belongs to the runs is the experimenter's call)")
            if name == "bottoming_contact":
                entry["note"] = ("static test only: the dynamic model has no contact system; the runs' compression "
                                 "stays below the contact onset" if _runs_below_contact(result, static)
                                 else "static test only: not in the dynamic model (no contact system)")
            effects.append(entry)
    for dec in accepted:
        c = dec.candidate
        keys = [p.key for p in c.params]
        values = [p.get(spec1) for p in c.params]
        element = c.element.as_dict() if c.element is not None else None
        if c.kind == "refit":
            refit.update(dict(zip(keys, values)))
            if element is not None:
                refit_elements.update({k: element for k in keys})
        else:
            entry = {"effect": c.name}
            if effect_of(c).velocity_dependent:
                entry["acts_on"] = c.acts_on
            entry.update({"parameters": report_parameters(c.name, dict(zip(keys, values)), spec1, spec0),
                          "standard_errors": dict(zip(keys, dec.std_errors or [])),
                          "evidence": evidence_text(c, c.acts_on, dec, diag, static), "source": "dynamic runs",
                          "element": element})
            if effect_of(c).velocity_dependent:
                entry["why_acts_on"] = _why_acts_on(c, sel)
            effects.append(entry)
    if sel is not None:
        for dec in sel.decisions:
            if not dec.accepted:
                not_added.append(dec.as_dict())
    if static is not None:
        for s in static.steps:
            if not s.accepted:
                not_added.append({"candidate": s.candidate, "kind": s.kind, "source": "static test",
                                  "note": f"not added: its gain {(s.ssr_before - s.ssr_after) / s.sigma2:.4g} noise "
                                          f"units is within the noise (threshold {s.threshold:.4g})"})
    report["parameters_refit"] = refit
    report["effects_added"] = effects
    report["elements_refit"] = refit_elements
    report["error_after"] = summary(after)
    hb_after = result.hb_values_after
    if m.runs and hb_after and all(v is not None for v in hb_after):
        # the same errors of the calibrated model's harmonic-balance orbit (what the refit saw),
        # beside the time domain's (error_after: the Drake simulation of the whole records)
        report["error_after_harmonic_balance"] = summary(_errors(m, hb_after))
    runs = []
    floors, broadband_floors, noise_rows = {}, {}, []
    for run, ri, b, a in zip(m.runs, result.run_inputs, before, after):
        ac = float(np.sqrt(np.mean((run.mass - run.mass.mean()) ** 2)))
        mn = ri.mass_noise
        sensor_var = float(np.var(mn.sensor)) + mn.broadband_rms ** 2 + mn.masked_variance
        floor = math.sqrt(sensor_var) / ac  # what a perfect model scores on the raw signal
        floors[run.file] = floor
        broadband_floors[run.file] = mn.broadband_rms / ac
        runs.append({"file": run.file, "error_before_db": b.error_db, "error_after_db": a.error_db,
                     "nrmse_before": b.nrmse, "nrmse_after": a.nrmse, "noise_floor_nrmse": floor,
                     "broadband_floor_nrmse": mn.broadband_rms / ac, "frequency_hz": run.frequency_hz})
        noise_rows.append({"file": run.file, "mass": mn.as_dict(), "base": ri.base_noise.as_dict()})
    report["runs"] = runs
    if result.validation_inputs:
        report["validation"] = validation_table(*result.validation_inputs, m.runs, runs)
        by_file = {r["file"]: r for r in report["validation"]["runs"]}
        for row in runs:
            v = by_file.get(row["file"])
            if v is not None:
                row.update({"fit_output_error": v["fit_output_error"],
                            "held_out_output_error": v["held_out_output_error"],
                            "at_noise_floor": v["at_noise_floor"]})
    # ---- beyond the contract
    if floors:
        mains = sorted({r["mass"]["mains_hz"] for r in noise_rows if r["mass"]["mains_hz"]})
        report["noise_floor"] = {
            "waveform_nrmse": float(np.mean(list(floors.values()))),
            "broadband_waveform_nrmse": float(np.mean(list(broadband_floors.values()))),
            "mains_hz": mains[0] if mains else None,
            "mean_variance_shares_mass": {k: float(np.mean([r["mass"]["variance_shares"][k] for r in noise_rows]))
                                          for k in ("model", "mains", "drift", "broadband")},
            "definition": "each channel is split by one least-squares fit into the model's part (the forcing "
                          "harmonics k f and the sub-harmonics j f/2, j f/3 found in it) and the sensors' part: mains "
                          "lines (the 50 or 60 Hz family detected from the record, off the forcing harmonics), drift "
                          "(Legendre degree 1-3) and broadband noise; a mains line on a forcing harmonic is hum's, and masked in "
                          "model and measurement alike, when the other runs show hum of its size there. waveform_nrmse is the NRMSE a perfect model "
                          "shows on the raw signal (sensor part and broadband over the AC RMS); the loop stops on the "
                          "broadband part alone (the target of its output error is the signal without mains and "
                          "drift), so hum cannot pass for a model at its floor",
            "treated_as_measurement_noise": noise_rows}
    report["effects_not_added"] = not_added
    unexplained = []
    suspect = suspect_runs(m.data_quality)
    for r in runs:
        if r["nrmse_after"] > UNEXPLAINED_RATIO * r["noise_floor_nrmse"]:
            unexplained.append(f"{r['file']}: NRMSE after {r['nrmse_after']:.3g} is {r['nrmse_after'] / r['noise_floor_nrmse']:.2g} "
                               f"x its noise floor {r['noise_floor_nrmse']:.3g}"
                               + (f" (suspect data: {suspect[r['file']]}; see warnings)"
                                  if r["file"] in suspect else ""))
    if static is not None:
        report["static_error_before"] = static_error(static, result.static_before_n)
        report["static_error_after"] = static_error(static, result.static_after_n)
        rms = static.rms_n()
        if rms > UNEXPLAINED_RATIO * static.noise_n:
            unexplained.append(f"static test: residual {rms:.3g} N rms above its noise estimate {static.noise_n:.3g} N")
        resid = static.residual_n()
        worst = np.argsort(-np.abs(resid))[:3]
        split = hysteresis_split(static.deflection_m, static.force_n, static.loading)
        report["static_test"] = {
            "file": static_file(m), "points": int(static.force_n.size),
            "rms_residual_declared_n": static.rms_n(static.baseline), "rms_residual_final_n": rms,
            "noise_estimate_n": static.noise_n, "accepted": static.accepted,
            "parameters": static.params_final, "standard_errors": static.std_errors_final,
            "loading_unloading_split_n": float(np.mean(split["split_n"])) if split["split_n"].size else None,
            "split_implied_w": float(np.median(split["w"])) if split["w"].size else None,
            "largest_residuals": [{"deflection_mm": float(static.deflection_m[i] * 1e3),
                                   "branch": "loading" if static.loading[i] else "unloading",
                                   "residual_n": float(resid[i])} for i in worst],
            "steps": [s.as_dict() for s in static.steps],
            "rejected_on_physics": static.rejected,
            "both_directions": static.both_directions}
        if "nonlinear_stiffness" in static.accepted and m.runs and m.stack is None:
            unexplained.append("the static test's force law is not the declared linear spring (nonlinear_stiffness "
                               "in the static fit); the dynamic model keeps a linear spring (its tangent stiffness "
                               "refit at most): fine for small motions about the operating point only")
    if m.runs:
        unexplained += missing_resonances(m.runs, before, after, suspect=suspect)
        report["residual_whiteness"] = residual_whiteness(m.runs, result.run_inputs, result.predictions_after)
        sel = result.selection
        if sel is not None and sel.final_refit is not None and sel.final_refit.jacobian is not None:
            report["fitted_parameters"] = fitted_parameter_statistics(sel)
    report["unexplained"] = unexplained
    report["vocabulary"] = {"contract": list(VOCABULARY), "added_by_this_project": list(ADDED_NAMES)}
    report["model_before"] = spec_summary(spec0, m.velocity_scale_m_s)
    report["model_after"] = spec_summary(spec1, m.velocity_scale_m_s)
    if m.runs:
        report["diagnostics"] = {k: diag[k] for k in ("signature_regression", "describing_functions", "damping_law",
                                                      "phase", "held_out") if k in diag}
        report["solver"] = {"integrator": "runge_kutta5", "accuracy": DEFAULT_ACCURACY,
                            "simulations": diag.get("simulations"), "processes": diag.get("jobs"),
                            "output_error_before": diag.get("S_before"), "output_error_after": diag.get("S_after"),
                            "samples": diag.get("n_samples")}
    report["warnings"] = list(m.warnings)
    report["data_quality"] = [f.as_dict() for f in m.data_quality]
    say(f"error before: {report['error_before']}; after: {report['error_after']}")
    say(f"parameters refit: {refit}; effects added: {[e['effect'] for e in effects]}")
    return rep.json_ready(report)


def missing_resonances(runs, before, after, min_error_db=1.5, min_peak_db=2.0, suspect=None) -> list:
    """Sentences on peaks of the measured transmissibility (a local maximum in frequency, at
    least min_peak_db above one neighbour) where the calibrated model stays more than
    min_error_db off: a resonance the model lacks; and every run still more than 3 dB off.
    ``suspect``: {run file: why its data are doubted} (data_quality.suspect_runs); those runs
    are no evidence about the model: left out of the peaks, and said so."""
    suspect = suspect or {}
    order = sorted((i for i in range(len(runs)) if runs[i].file not in suspect), key=lambda i: runs[i].frequency_hz)
    T = [20 * math.log10(before[i].transmissibility_measured) for i in order]
    out = []
    for j in range(len(order)):
        left = T[j - 1] if j > 0 else -math.inf
        right = T[j + 1] if j + 1 < len(order) else -math.inf
        i = order[j]
        lower = min(x for x in (left, right) if math.isfinite(x)) if len(order) > 1 else T[j]
        if T[j] >= max(left, right) and T[j] - lower > min_peak_db and abs(after[i].error_db) > min_error_db:
            out.append(f"the measured transmissibility peaks at {runs[i].frequency_hz:g} Hz ({T[j]:.1f} dB, "
                       f"{T[j] - lower:.1f} dB above a neighbour) where the calibrated model is "
                       f"{after[i].error_db:+.1f} dB off: a resonance the single-degree-of-freedom model lacks "
                       "(a second mode, a mounting resonance)")
    for i in sorted(range(len(runs)), key=lambda i: runs[i].frequency_hz):
        if runs[i].file in suspect and abs(after[i].error_db) > min_error_db:
            out.append(f"the calibrated model is {after[i].error_db:+.1f} dB off at {runs[i].frequency_hz:g} Hz, but "
                       f"{runs[i].file}'s data are suspect ({suspect[runs[i].file]}; see warnings): not evidence "
                       "about the model")
    off = [i for i in sorted(range(len(runs)), key=lambda i: runs[i].frequency_hz) if abs(after[i].error_db) > 3.0]
    if off:
        out.append("the calibrated model stays more than 3 dB off at " + ", ".join(
            f"{runs[i].frequency_hz:g} Hz ({after[i].error_db:+.1f} dB"
            + (f"; suspect data: {suspect[runs[i].file]}" if runs[i].file in suspect else "") + ")" for i in off))
    return out


def residual_whiteness(runs, run_inputs, predictions, max_lag=20) -> list:
    """Per run: autocorrelation of the final residual (model - measured without its sensor
    part) at lags 1..max_lag; white noise keeps 95 % of them within +-1.96 / sqrt(N)."""
    out = []
    for run, ri, pred in zip(runs, run_inputs, predictions):
        y = ri.mass_target * run.output_scale
        r = np.asarray(pred, dtype=float) - y
        if run.quantity == "displacement":
            r = r - r.mean()
        r = r - r.mean()
        d = float(r @ r)
        lags = range(1, min(max_lag, r.size - 1) + 1)
        rho = [float(r[:-k] @ r[k:]) / d if d > 0 else 0.0 for k in lags]
        bound = 1.96 / math.sqrt(r.size)
        outside = float(np.mean(np.abs(rho) > bound)) if rho else 0.0
        out.append({"file": run.file, "lag1": rho[0] if rho else None, "autocorrelation": rho,
                    "bound_95": bound, "share_outside": outside, "white": outside <= 0.1})
    return out


def fitted_parameter_statistics(sel) -> dict:
    """Every parameter of the final joint refit: value, standard error (scaled by the residual
    variance in noise units, S / (N - p), when the model is not at its floor) and correlations."""
    res = sel.final_refit
    keys = [p.key for p in sel.params]
    J = res.jacobian
    n, p = J.shape
    # the frequency domain's S counts the record's noise outside the lines too (harmonic_cost): the
    # residual variance is that of the lines' residual
    offset = getattr(sel, "offset", 0.0)
    variance = (res.S - offset) / max(n - p, 1)
    scale = math.sqrt(max(1.0, variance))
    return {"keys": keys, "values": dict(zip(keys, res.values)),
            "standard_errors": dict(zip(keys, [v * scale for v in res.std_errors])),
            "residual_variance_in_noise_units": variance,
            "correlation": correlation_matrix(J),
            "note": "from the last joint refit of every accepted parameter (windowed records); standard errors "
                    "from (J^T J)^-1 scaled by S / (N - p) when above 1 (the misfit, not only the noise)"}


def calibrated_model(result):
    """The final RigModel of OUT_DIR/model.json: the selection's, or for a static-only test the
    declared one with the static test's spring (its k, or its stack's disks)."""
    m = result.measurement
    model = result.spec_after
    static = result.static
    if static is not None and not m.runs and m.stack is None and static.final.linear_stiffness_n_per_m:
        model = model.with_element(model.element("spring").with_values(
            stiffness_n_per_m=max(static.final.linear_stiffness_n_per_m, 1e-9)))
    elif static is not None and not m.runs and m.stack is not None:
        model = model.with_element(static.final.element("stack"))
    note = ("mass_kg is the measurement's placeholder (a static-only test)" if not m.runs else "")
    return model.with_(name=f"calibrated-{m.name}",
                       description=f"calibrated from {m.name} by qzs_drake.calibrate. {note}".strip())


def calibrated_model_document(result) -> dict:
    """OUT_DIR/model.json: the final model as a ``qzs-model/1`` document
    (qzs_drake.params.model_file.model_document), which ``load_model`` reads (sweep, frf,
    linearize, study), with the provenance: ``static_model`` (the static test's fitted
    parameters, report units) and ``calibration`` (measurement, errors after, what was added
    and refit)."""
    m = result.measurement
    static = result.static
    r = result.report
    calibration = {"measurement": m.name, "report": "report.json", "error_after": r.get("error_after"),
                   "effects_added": [e["effect"] for e in r.get("effects_added", [])],
                   "parameters_refit": r.get("parameters_refit", {})}
    if "static_error_after" in r:
        calibration["static_error_after"] = r["static_error_after"]
    provenance = {"calibration": calibration}
    if static is not None:
        provenance["static_model"] = static.params_final
    return model_document(calibrated_model(result), provenance=provenance)


def _static_element(candidate, name, m):
    """The element a static test's effect or refit sets in the calibrated model: the dynamic
    candidate's, or for a static-only test the spring it carries into model.json (its k, or
    its stack's disks); None: the static model only (friction, backlash, contact, and every
    finding of a linear-spring rig's static test, which the dynamic model does not take over)."""
    if candidate is not None:
        return candidate.element.as_dict()
    if m.runs or name not in ("k_n_per_mm", "cone_height_mm", "youngs_modulus_gpa", "spring_mismatch"):
        return None
    return {"type": "disk_stack" if m.stack is not None else "linear_spring",
            "name": "stack" if m.stack is not None else "spring", "between": ["mass", "base"]}


def _named(name):
    return Candidate(name, "", ())


def _why_acts_on(cand, sel) -> str:
    """Why the relative or the absolute form was chosen: the rival form's outcome."""
    other = "absolute" if cand.acts_on == "relative" else "relative"
    effect = effect_of(cand)
    rival = next((d for d in sel.decisions if effect_of(d.candidate) is effect and d.candidate.acts_on == other), None)
    if rival is None:
        return f"only the {cand.acts_on} form was a candidate"
    if rival.tested and rival.S_after is not None:
        return (f"the {other} form was refit too and left S = {rival.S_after:.6g} against {sel.S:.6g} for the "
                f"{cand.acts_on} one at the end")
    share = rival.held_out_share
    text = (f"the {other} form explains {share:+.0%} of the held-out equation error (this one "
            f"{next((d.held_out_share for d in sel.decisions if d.candidate is cand), 0.0) or 0.0:+.0%})"
            if share is not None else f"the {other} form was not reached")
    return f"{text}; {rival.note}" if rival.note else text


def static_error(static, predicted_n) -> dict:
    """The contract's static error of a prediction at the measured points: rms of
    (model - measured) along the measured path, and that over rms(F - mean F)."""
    r = np.asarray(predicted_n) - static.force_n
    rms = float(np.sqrt(np.mean(r ** 2)))
    ac = float(np.sqrt(np.mean((static.force_n - static.force_n.mean()) ** 2)))
    return {"rms_residual_n": rms, "nrmse": rms / ac if ac > 0 else None}


def static_file(m):
    return m.static_test.file if m.static_test else None


def _runs_below_contact(result, static) -> bool:
    if result.equation_error is None:
        return True
    z = result.equation_error.states(0.0)[0]
    Dc = static.final.contact_deflection_m - static.final.zero_offset_m
    try:
        D0 = static_deflection_m(result.spec_after)
    except ValueError:
        return False
    return bool(D0 + np.max(z) < Dc)


# -------------------------------------------------------------------- files
def _write(tmp: Path, result: CalibrationResult, plots: bool):
    import json

    m = result.measurement
    for run, before, after in zip(m.runs, result.predictions_before, result.predictions_after):
        for folder, values in ((tmp, after), (tmp / "before", before)):
            path = folder / run.file
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(rep.prediction_csv(run.time_s, values, run.output_column))
    if result.static is not None:
        d_mm = result.measurement.static_test.deflection_m * 1e3
        for folder, values in ((tmp, result.static_after_n), (tmp / "before", result.static_before_n)):
            folder.mkdir(parents=True, exist_ok=True)
            (folder / "static.csv").write_text(rep.static_csv(d_mm, values))
    (tmp / "report.json").write_text(json.dumps(result.report, indent=2) + "\n")
    (tmp / "model.json").write_text(json.dumps(rep.json_ready(calibrated_model_document(result)), indent=2) + "\n")
    if not plots:
        return
    if m.runs:
        rows = result.report["runs"]
        before_e = _errors(m, result.predictions_before)
        after_e = _errors(m, result.predictions_after)
        rep.plot_transmissibility(tmp / "transmissibility.png", [r["frequency_hz"] for r in rows],
                                  [e.transmissibility_measured for e in before_e],
                                  [e.transmissibility_model for e in before_e],
                                  [e.transmissibility_model for e in after_e], m.runs[0].quantity)
        diag = result.diagnostics
        rep.plot_signatures(tmp / "residual_signatures.png", diag["signature_regression"],
                            diag["describing_functions"], diag["phase"])
        ee = result.equation_error
        e0, z0, zd0, meas0 = ee.residual_force(result.spec_before)
        e1, z1, zd1, meas1 = ee.residual_force(result.spec_after)
        rep.plot_restoring_force(tmp / "restoring_force_surface.png", (z0, zd0, meas0, meas0 - e0),
                                 (z1, zd1, meas1, meas1 - e1), [r.file for r in m.runs])
        unit = "mass acceleration (m/s^2)" if m.runs[0].quantity == "acceleration" else "mass displacement (mm)"
        rep.plot_waveforms(tmp / "waveforms.png", m.runs, result.predictions_before, result.predictions_after,
                           m.runs[0].output_scale, unit, [ri.mass_target for ri in result.run_inputs])
        rep.plot_residual_spectra(tmp / "residual_spectrum.png", m.runs, result.predictions_after,
                                  result.report["noise_floor"]["treated_as_measurement_noise"], m.runs[0].output_scale,
                                  result.predictions_before)
    if result.static is not None:
        rep.plot_static(tmp / "static.png", result.static)
