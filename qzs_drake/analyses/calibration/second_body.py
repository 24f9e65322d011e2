"""A missing mode (issue 17 point 3): a second body under the isolator, as a data change.

When the residual shows a resonance the model has no mode for (pipeline.missing_resonances:
the measured transmissibility peaks where the calibrated single-degree-of-freedom model is
off), the loop proposes the rig's frame -- a top plate, or the shaker's armature -- as a
second body ``frame`` between the isolator and the shaker: every element that joined the
mass to ``base`` joins it to ``frame``, and the frame stands on ``base`` through its own
spring ``mount`` (linear_spring) and damper ``mount_damper`` (viscous).  That is the shipped
model ``two-mass-isolator`` (qzs_drake/params/two-mass-isolator.json, docs/one_model.md): a
RigModel with a second Body, no new code in the elements or the Drake systems.

Its parameters, in report units: the frame's mass ``frame_mass_kg``, the mount's own
frequency ``mount_frequency_hz`` = sqrt(k_mount / m_frame) / 2 pi and damping ratio
``mount_damping_ratio`` = c_mount / (2 sqrt(k_mount m_frame)).  They are fitted in the
frequency domain (harmonic_cost: each run's measured harmonics against harmonic balance, which
solves two bodies as it solves one) from several starting frame masses (the mass ratio is
the least determined), and judged on runs the fit has not seen (cross_validation).  The
frame is unmeasured, so the restoring-force equation error, which needs every body's motion,
does not apply to it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import least_squares

from qzs_drake.analyses.calibration.cross_validation import CrossValidation
from qzs_drake.analyses.calibration.effects.base import Param
from qzs_drake.analyses.calibration.model_forces import BASE, MASS
from qzs_drake.analyses.calibration.simulation import SimulationError
from qzs_drake.elements.registry import make_element
from qzs_drake.params.model import Body, RigModel

FRAME = "frame"
MOUNT = "mount"
MOUNT_DAMPER = "mount_damper"
START_MASS_RATIOS = (0.1, 0.3, 1.0)  # the grid: the frame's mass as these shares of the isolated mass ...
GRID_FREQUENCY_SHARES = (0.85, 1.0, 1.15)  # ... the mount's frequency as these shares of the resonance's ...
GRID_DAMPING_RATIOS = (0.05, 0.15, 0.4)  # ... and these damping ratios
START_POINTS = 2  # a local fit from this many of the grid's best ...
MAX_EVALUATIONS = 60  # ... of at most this many evaluations of every run
FAILED_RESIDUAL = 1e3  # the normalised residual of a line where harmonic balance has no solution
MIN_FRAME_KG = 1e-3


def _between(e) -> tuple:
    return tuple(FRAME if n == BASE else n for n in e.between)


def with_frame(model: RigModel, frame_mass_kg: float, mount_frequency_hz: float,
               mount_damping_ratio: float) -> RigModel:
    """``model`` with the frame under its isolator (module docstring), or, if it has one, with the
    frame's values changed.  Raises ValueError for a non-positive mass or frequency."""
    if not (frame_mass_kg > 0 and mount_frequency_hz > 0 and mount_damping_ratio >= 0):
        raise ValueError(f"frame {frame_mass_kg!r} kg, mount {mount_frequency_hz!r} Hz, ratio "
                         f"{mount_damping_ratio!r}: a frame needs a positive mass and frequency")
    k = frame_mass_kg * (2.0 * math.pi * mount_frequency_hz) ** 2
    c = 2.0 * mount_damping_ratio * math.sqrt(k * frame_mass_kg)
    mount = make_element("linear_spring", MOUNT, (FRAME, BASE), stiffness_n_per_m=k, preload_compression_m=0.0)
    damper = make_element("viscous", MOUNT_DAMPER, (FRAME, BASE), c_n_s_per_m=c)
    if FRAME in model.body_names:
        out = model.with_body_mass(FRAME, frame_mass_kg)
        return out.with_element(mount).with_element(damper)
    bodies = tuple(model.bodies) + (Body(FRAME, frame_mass_kg),)
    elements = tuple(e.renamed(between=_between(e)) if BASE in e.between else e for e in model.elements)
    return RigModel(model.name, bodies, elements + (mount, damper), model.excitation, model.sensors,
                    model.transmissibility, model.gravity_m_s2, model.description, model.citations,
                    dict(model.provenance), model.source, model.source_schema)


def frame_values(model: RigModel) -> tuple:
    """(frame_mass_kg, mount_frequency_hz, mount_damping_ratio) of a model with a frame."""
    m = model.masses_kg[model.body_index(FRAME)]
    k = model.element(MOUNT).value("stiffness_n_per_m")
    c = model.element(MOUNT_DAMPER).value("c_n_s_per_m")
    return m, math.sqrt(k / m) / (2.0 * math.pi), c / (2.0 * math.sqrt(k * m))


def frame_params(max_frequency_hz: float) -> list:
    """The frame's three parameters (effects.Param, report units)."""

    def setter(i):
        def set_(model, v):
            vals = list(frame_values(model))
            vals[i] = float(v)
            return with_frame(model, *vals)
        return set_

    return [Param("frame_mass_kg", lambda m: frame_values(m)[0], setter(0), MIN_FRAME_KG, 1e3, 1e-3),
            Param("mount_frequency_hz", lambda m: frame_values(m)[1], setter(1), 0.5, max_frequency_hz, 1e-2),
            Param("mount_damping_ratio", lambda m: frame_values(m)[2], setter(2), 1e-4, 2.0, 1e-3)]


@dataclass
class _Fit:
    spec: object
    S: float
    predictions: list
    values: list
    std_errors: list


def _local_fit(cost, start, params, max_evaluations: int = MAX_EVALUATIONS):
    """Bounded trust-region least squares (scipy's 'trf', Jacobian-scaled steps) of the normalised
    residual of ``cost`` in ``params`` from ``start``: the frame's parameters span decades and
    the calibration's Levenberg-Marquardt, unscaled, steps to their bounds from a grid point.
    A model with no periodic solution scores FAILED_RESIDUAL per line.  None when even the start
    has none."""
    x0 = np.array([p.get(start) for p in params], dtype=float)
    lo = np.array([p.lower for p in params])
    hi = np.array([p.upper for p in params])
    x0 = np.clip(x0, lo, hi)
    (S0, preds0), = cost.evaluate([start])
    if not math.isfinite(S0):
        return None
    n = cost.residual(preds0).size
    memo = {}

    def model(x):
        s = start
        for p, v in zip(params, x):
            s = p.set(s, float(v))
        return s

    def fun(x):
        key = tuple(np.round(x, 15))
        if key not in memo:
            try:
                (S, preds), = cost.evaluate([model(x)])
            except ValueError:
                S, preds = math.inf, None
            memo[key] = (cost.residual(preds), S, preds) if math.isfinite(S) else (np.full(n, FAILED_RESIDUAL), S, None)
        return memo[key][0]

    res = least_squares(fun, x0, bounds=(lo, hi), x_scale="jac", method="trf", max_nfev=max_evaluations,
                        diff_step=1e-4)
    r, S, preds = memo[tuple(np.round(res.x, 15))] if tuple(np.round(res.x, 15)) in memo else (None, math.inf, None)
    if preds is None:
        return None
    J = res.jac
    try:
        cov = np.linalg.inv(J.T @ J) * max(1.0, float(r @ r) / max(n - len(params), 1))
        se = [float(math.sqrt(max(v, 0.0))) for v in np.diag(cov)]
    except np.linalg.LinAlgError:
        se = [math.nan] * len(params)
    return _Fit(model(res.x), S, preds, [float(v) for v in res.x], se)


@dataclass
class FrameProposal:
    """The fitted frame and the evidence for and against it (S of harmonic_cost, per observation)."""

    resonance_hz: float
    spec: object = None
    values: dict = field(default_factory=dict)
    std_errors: dict = field(default_factory=dict)
    S_without: float = math.inf
    S_with: float = math.inf
    held_out_without: float = math.inf
    held_out_with: float = math.inf
    predictions: list = field(default_factory=list)
    held_out_runs: list = field(default_factory=list)  # per observation: (without, with) held-out S
    accepted: bool = False
    note: str = ""

    @property
    def held_out_gain(self) -> float:
        return self.held_out_without - self.held_out_with


def propose_frame(cost, spec, free_params, resonance_hz: float, S_without: float, predictions_without,
                  gain_threshold: float, progress=None) -> FrameProposal:
    """Fit the frame (module docstring) to ``cost`` (a HarmonicCost) from ``spec`` with its
    ``free_params`` refit beside it, from the best points of a grid about ``resonance_hz`` (the
    START_MASS_RATIOS, GRID_FREQUENCY_SHARES, GRID_DAMPING_RATIOS); accepted when the gain in S
    is above ``gain_threshold`` and the held-out S
    (cross-validation by whole runs, every parameter refit without each fold) is lower with it."""
    say = progress or (lambda msg: None)
    out = FrameProposal(resonance_hz, S_without=S_without)
    params = frame_params(max(4.0 * resonance_hz, 10.0)) + list(free_params)
    mass = spec.mass_kg
    # a coarse grid first (the LM from a light-damped start is lost: its first peak is 20 dB high),
    # then a bounded local fit (_local_fit) from the best START_POINTS of it, every parameter free
    grid = [(r, g * resonance_hz, z) for r in START_MASS_RATIOS for g in GRID_FREQUENCY_SHARES
            for z in GRID_DAMPING_RATIOS]
    scored = cost.evaluate([with_frame(spec, r * mass, f, z) for r, f, z in grid])
    ranked = sorted((S, k) for k, (S, _) in enumerate(scored) if math.isfinite(S))
    say(f"  frame grid: {len(grid)} models, best S {ranked[0][0]:.6g}" if ranked else "  frame grid: no solution")
    best = None
    for S_grid, k in ranked[:START_POINTS]:
        r, f, z = grid[k]
        res = _local_fit(cost, with_frame(spec, r * mass, f, z), params)
        if res is None:
            say(f"  frame from {r:g} x the mass, {f:.3g} Hz, ratio {z:g}: no fit")
            continue
        say(f"  frame from {r:g} x the mass, {f:.3g} Hz, ratio {z:g}: S {S_grid:.6g} -> {res.S:.6g}; "
            + ", ".join(f"{p.key} = {v:.4g}" for p, v in zip(params, res.values)))
        if best is None or res.S < best.S:
            best = res
    if best is None:
        out.note = "no frame fitted: harmonic balance found no periodic solution from any start"
        return out
    out.spec, out.S_with, out.predictions = best.spec, best.S, best.predictions
    out.values = {p.key: float(v) for p, v in zip(params, best.values)}
    out.std_errors = {p.key: float(v) for p, v in zip(params, best.std_errors)}
    cv = CrossValidation(cost)
    if not cv.available:
        out.note = "one observation: no held-out runs to judge a frame on"
        return out
    without = cv.held_out(spec, list(free_params), predictions_without)
    with_it = cv.held_out(best.spec, params, best.predictions)
    out.held_out_without, out.held_out_with = without.total, with_it.total
    out.held_out_runs = list(zip(without.S, with_it.S))
    gain = S_without - best.S
    out.accepted = bool(gain > gain_threshold and math.isfinite(with_it.total) and out.held_out_gain > 0.0)
    out.note = (f"S {S_without:.6g} -> {best.S:.6g} (gain {gain:.6g}, threshold {gain_threshold:.6g}); held out "
                f"{without.total:.6g} -> {with_it.total:.6g} ({cv.describe()})")
    return out


def transmissibility_error_db(predictions, observations) -> float:
    """RMS over observations of 20 log10 |model / measured| of the first harmonic (dB): the
    report's transmissibility error (errors.run_error), on the frequency domain's lines."""
    e = []
    for p, o in zip(predictions, observations):
        hit = np.flatnonzero(o.orders == o.nu)
        if hit.size and abs(o.measured[hit[0]]) > 0 and abs(p.first_harmonic()) > 0:
            e.append(20.0 * math.log10(abs(p.first_harmonic()) / abs(o.measured[hit[0]])))
    return float(math.sqrt(np.mean(np.square(e)))) if e else math.nan
