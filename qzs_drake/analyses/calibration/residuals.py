"""Tracing the residual: which physics is missing, on arrays (no simulation).

Restoring-force surface (Masri & Caughey 1979, "A nonparametric identification technique
for nonlinear dynamic problems", J. Appl. Mech. 46:433).  For the base-excited
single-degree-of-freedom rig, x upward, compression D = x_b - x:

    m (a_mass + g) = F(D, dD/dt)                                  (1)

so the measured mass acceleration, times the mass, *is* the force the stack and dampers
exert, as a function of the relative state (z = D - mean D, dz/dt) that both measured
channels give.  Each run's steady state is periodic at f: both channels are replaced by
their harmonic fits (signals.Periodic; integration is then exact, without drift), and
the relation (1) is sampled on one period.

* ``EquationError``: the residual force e = m (a + g) - F_model(D, dz/dt) on that grid,
  divided by m and by the run's RMS mass acceleration (so every run weighs alike), for
  any RigModel of the isolator (model_forces: the elements' own laws on arrays).  The mean
  compression of each run is the model's own: the mean of (1) over a period, mean F_model =
  m g (a periodic steady state has no mean acceleration).
  A sensor delay tau (mass channel late) is applied exactly in the harmonic domain:
  a_true(t) = a_measured(t + tau).
* ``signature_regression``: the residual of a model regressed on each candidate effect's
  signature (the change of the residual per unit of the effect's parameter, e.g.
  tanh(dz/dt / v_s) for Coulomb friction, F_spring tanh(...) for edge friction,
  |dz/dt| dz/dt for quadratic damping, the jerk for a delay); gives the coefficient, the
  share of the residual it explains, and the share on held-out runs.
* ``describing_functions``: equivalent stiffness and damping of the first harmonic,
  K_eq + i w C_eq = F_1 / Z_1, measured and modelled, per run, against frequency and
  relative amplitude: viscous error -> constant Delta C_eq; Coulomb or edge friction ->
  Delta C_eq ~ 4 F_c / (pi w |Z|); quadratic -> Delta C_eq ~ 8 c2 w |Z| / (3 pi)
  (equivalent linearisation, e.g. Worden & Tomlinson 2001, "Nonlinearity in Structural
  Dynamics", ch. 2).
* ``phase_delay``: the cross-channel delay from the phase error of the first harmonic
  against frequency, Delta phi = 2 pi f tau + const (least squares).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from qzs_drake.analyses.calibration.model_forces import (restoring_force_n, sensor_delay_s, sensor_gain,
                                                         static_deflection_m)
from qzs_drake.analyses.calibration.signals import Periodic, fit_periodic

GRID_POINTS = 128


@dataclass(frozen=True)
class Cycle:
    """One run's periodic part: harmonic fits of the two measured channels (SI)."""

    file: str
    frequency_hz: float
    quantity: str  # "acceleration" (fits of accelerations) | "displacement" (of displacements)
    base: Periodic
    mass: Periodic

    def __post_init__(self):
        object.__setattr__(self, "_basis", {})

    def _grid_basis(self, n_points: int, n_harmonics: int) -> np.ndarray:
        key = (n_points, n_harmonics)
        if key not in self._basis:
            t = np.arange(n_points) / (n_points * self.frequency_hz)
            k = np.arange(1, n_harmonics + 1)
            self._basis[key] = np.exp(1j * np.outer(t, k * 2.0 * math.pi * self.frequency_hz))
        return self._basis[key]

    def relative_state(self, delay_s: float = 0.0, n_points: int = GRID_POINTS, gain: float = 1.0):
        """(z m, dz/dt m/s, mass acceleration m/s^2, mass velocity m/s) on one period, the mass
        channel advanced by delay_s and divided by its sensor gain.

        Harmonics that are not significant (signals.Periodic.significant) are dropped first.
        """
        base = self.base.significant().coefficients
        mass = self.mass.significant().coefficients
        K = max(base.size, mass.size)
        b = np.zeros(K, complex)
        mc = np.zeros(K, complex)
        b[:base.size] = base
        mc[:mass.size] = mass
        kw = np.arange(1, K + 1) * 2.0 * math.pi * self.frequency_hz
        if delay_s:
            mc = mc * np.exp(1j * kw * delay_s)
        if gain != 1.0:
            mc = mc / gain
        E = self._grid_basis(n_points, K)
        if self.quantity == "acceleration":
            z_c = (b - mc) / (1j * kw) ** 2
            acc_c = mc  # AC-coupled: no mean
            vel_c = mc / (1j * kw)
        else:
            z_c = b - mc
            acc_c = mc * (1j * kw) ** 2
            vel_c = mc * (1j * kw)
        M = E @ np.column_stack([z_c, z_c * (1j * kw), acc_c, vel_c])
        return M[:, 0].real, M[:, 1].real, M[:, 2].real, M[:, 3].real



def mean_deflection_m(model, z, zdot, v=None) -> np.ndarray:
    """Per run (rows of ``z``), the mean compression D0 (m) of a periodic orbit: Newton on
    mean_t F_model(D0 + z, dz/dt) = m g, since the mass's mean acceleration is zero.

    ``z``, ``zdot``: the zero-mean relative motion (m, m/s) on one period, runs x points;
    ``v``: the mass velocity (m/s), needed by damping to the ground.  With an asymmetric spring
    (a disk stack near its flat) D0 differs from the static compression: the orbit drifts
    (for F = k D + k2 D^2, D0 - D_static ~ -k2 <z^2> / k).  The slope is the mean spring
    stiffness (the dampers' dependence on D, through the edge friction's F_spring, is
    left out of the slope: Newton still converges).
    """
    z = np.atleast_2d(np.asarray(z, dtype=float))
    zdot = np.atleast_2d(np.asarray(zdot, dtype=float))
    load = model.mass_kg * model.gravity_m_s2
    D0 = np.full(z.shape[0], static_deflection_m(model))
    tol = 1e-12 + 1e-10 * abs(float(D0[0]))
    for _ in range(40):
        D = D0[:, None] + z
        total, k = restoring_force_n(model, D, zdot, v, with_stiffness=True)
        slope = np.maximum(k.mean(axis=1), 1e-3)
        step = np.clip((total.mean(axis=1) - load) / slope, -2e-4, 2e-4)
        D0 = D0 - step
        if np.max(np.abs(step)) < tol:
            break
    return D0

def cycles_from_inputs(run_inputs) -> list:
    return [Cycle(ri.file, ri.frequency_hz, ri.quantity, ri.base, ri.mass) for ri in run_inputs]



MIN_BLOCK_PERIODS = 4  # a time block holds at least this many periods of the forcing
MAX_BLOCKS = 4


def time_block_cycles(run, run_input, max_blocks: int = MAX_BLOCKS) -> list:
    """One run's record cut into blocks of whole periods, one Cycle per block (harmonic fits
    of the cleaned channels on that block alone), so that a single-run measurement can
    still hold data out: the equation error's folds alternate blocks of time instead of
    runs (issue 7 point 3).  Fewer than two blocks of MIN_BLOCK_PERIODS periods: the whole
    record's cycle.  Block k is named ``"<file> [block k/n]"``."""
    ri = run_input
    t = np.asarray(ri.time_s, dtype=float)
    f = ri.frequency_hz
    periods = int(math.floor((t[-1] - t[0]) * f + 1e-9))
    n_blocks = min(int(max_blocks), periods // MIN_BLOCK_PERIODS)
    whole = Cycle(ri.file, f, ri.quantity, ri.base, ri.mass)
    if n_blocks < 2:
        return [whole]
    base_clean = np.asarray(run.base, dtype=float) - ri.base_noise.sensor
    mass_clean = np.asarray(ri.mass_target, dtype=float)
    span = (periods // n_blocks) / f
    out = []
    for k in range(n_blocks):
        sel = (t >= t[0] + k * span - 1e-12) & (t < t[0] + (k + 1) * span - 1e-12)
        base = fit_periodic(t[sel], base_clean[sel], f, ri.n_harmonics)
        mass = fit_periodic(t[sel], mass_clean[sel], f, ri.n_harmonics)
        out.append(Cycle(f"{ri.file} [block {k + 1}/{n_blocks}]", f, ri.quantity, base, mass))
    return out


class EquationError:
    """Equation error (restoring-force residual) of models on a set of run cycles."""

    def __init__(self, cycles, n_points: int = GRID_POINTS):
        self.cycles = list(cycles)
        self.n_points = n_points
        self._states = {}

    def states(self, delay_s: float, gain: float = 1.0):
        """(z, dz/dt, mass acceleration, mass velocity), runs x points (see Cycle.relative_state)."""
        key = (round(float(delay_s), 12), round(float(gain), 12))
        if key not in self._states:
            if len(self._states) > 64:
                self._states.clear()
            z, zd, a, v = zip(*(c.relative_state(delay_s, self.n_points, gain) for c in self.cycles))
            self._states[key] = (np.array(z), np.array(zd), np.array(a), np.array(v))
        return self._states[key]

    def mean_deflection_m(self, model, z, zdot, v=None) -> np.ndarray:
        """Per run, the orbit's mean compression (module function ``mean_deflection_m``)."""
        return mean_deflection_m(model, z, zdot, v)

    def residual_force(self, model):
        """(e in N (runs x points), z, dz/dt, measured restoring force m(a+g) - m g in N)."""
        z, zd, a, v = self.states(sensor_delay_s(model), sensor_gain(model))
        D0 = self.mean_deflection_m(model, z, zd, v)
        predicted = restoring_force_n(model, D0[:, None] + z, zd, v) - model.mass_kg * model.gravity_m_s2
        measured = model.mass_kg * a
        return measured - predicted, z, zd, measured

    def residuals(self, model, runs=None) -> np.ndarray:
        """Normalised residual (runs x points): e / (m rms(a_measured)) per run."""
        e, _, _, measured = self.residual_force(model)
        scale = np.sqrt(np.mean(measured ** 2, axis=1))[:, None]
        r = e / scale
        return r if runs is None else r[list(runs)]

    def cost(self, model, runs=None) -> float:
        """Mean over runs of the mean squared normalised residual."""
        return float(np.mean(self.residuals(model, runs) ** 2))


# ------------------------------------------------------------ signatures
def signature_regression(ee: EquationError, spec, candidates, folds=2) -> list:
    """Regress the residual of the model ``spec`` on each candidate's signature.

    ``candidates``: objects with ``name`` and ``signature_spec(model)`` -> (the model
    with the candidate's parameter moved by one finite step, step size in report units)
    (effects.Candidate).  For each: the least-squares coefficient (report units, a
    first-order estimate of the parameter change), the share of the residual sum of
    squares it removes on all runs, and on held-out runs (fit on the other folds).
    """
    r0 = ee.residuals(spec)
    n_runs = r0.shape[0]
    fold_of = np.arange(n_runs) % folds
    out = []
    for cand in candidates:
        try:
            moved, step = cand.signature_spec(spec)
            if moved is None:
                continue
            sig = (ee.residuals(moved) - r0) / step  # d residual / d parameter
        except (ValueError, RuntimeError, FloatingPointError):
            continue  # one step along the candidate leaves the model without a solution
        coef = -float(np.sum(sig * r0) / max(np.sum(sig * sig), 1e-300))
        total = float(np.sum(r0 ** 2))
        share = 1.0 - float(np.sum((r0 + coef * sig) ** 2)) / total
        held_gain, held_total = 0.0, 0.0
        for k in range(folds):
            train, test = fold_of != k, fold_of == k
            if not train.any() or not test.any():
                continue
            ck = -float(np.sum(sig[train] * r0[train]) / max(np.sum(sig[train] ** 2), 1e-300))
            held_total += float(np.sum(r0[test] ** 2))
            held_gain += float(np.sum(r0[test] ** 2) - np.sum((r0[test] + ck * sig[test]) ** 2))
        out.append({"candidate": cand.key, "coefficient": coef, "residual_share": share,
                    "held_out_share": held_gain / held_total if held_total else 0.0,
                    "signature": sig})
    out.sort(key=lambda d: -d["held_out_share"])
    return out


# -------------------------------------------------------- describing functions
def describing_functions(ee: EquationError, spec) -> list:
    """Per run: first-harmonic equivalent stiffness (N/m) and damping (N s/m), measured and model.

    K_eq + i w C_eq = R_1 / Z_1, with R_1, Z_1 the first-harmonic complex amplitudes of
    the restoring force (model: F_model - m g; measured: m a) and of z (compression).
    """
    e, z, zd, measured = ee.residual_force(spec)
    model = measured - e
    n = z.shape[1]
    basis = np.exp(-2j * math.pi * np.arange(n) / n)
    out = []
    for i, c in enumerate(ee.cycles):
        w = 2.0 * math.pi * c.frequency_hz
        Z1 = 2.0 * np.mean(z[i] * basis)
        rows = {}
        for label, force in (("measured", measured[i]), ("model", model[i])):
            R1 = 2.0 * np.mean(force * basis)
            H = R1 / Z1  # force on the mass per unit compression: K_eq + i w C_eq
            rows[label] = (float(H.real), float(H.imag / w))
        out.append({"file": c.file, "frequency_hz": c.frequency_hz,
                    "relative_amplitude_m": float(abs(Z1)),
                    "relative_velocity_amplitude_m_s": float(abs(Z1) * w),
                    "k_eq_measured_n_per_m": rows["measured"][0], "c_eq_measured_n_s_per_m": rows["measured"][1],
                    "k_eq_model_n_per_m": rows["model"][0], "c_eq_model_n_s_per_m": rows["model"][1]})
    return out


def damping_law_fit(rows) -> dict:
    """Which law explains Delta C_eq (measured - model) across runs: shares of variance.

    Regressors (equivalent linearisation): constant (viscous), 1/(w|Z|) (Coulomb/edge
    friction, coefficient 4 F_c / pi), w|Z| (quadratic, coefficient 8 c2 / (3 pi)).
    Returns each single-regressor fit's coefficient and R^2.
    """
    dc = np.array([r["c_eq_measured_n_s_per_m"] - r["c_eq_model_n_s_per_m"] for r in rows])
    v = np.array([r["relative_velocity_amplitude_m_s"] for r in rows])
    laws = {"viscous": np.ones_like(v), "friction": 1.0 / v, "quadratic": v}
    out = {}
    ss = float(np.sum(dc ** 2))
    for name, x in laws.items():
        coef = float(x @ dc / (x @ x))
        r2 = 1.0 - float(np.sum((dc - coef * x) ** 2)) / ss if ss > 0 else 0.0
        out[name] = {"coefficient": coef, "r2": r2}
    out["implied"] = {"c_n_s_per_m": out["viscous"]["coefficient"],
                      "friction_force_n": out["friction"]["coefficient"] * math.pi / 4.0,
                      "c2_n_s2_per_m2": out["quadratic"]["coefficient"] * 3.0 * math.pi / 8.0}
    return out


# -------------------------------------------------------------- delay
def phase_delay(frequencies_hz, phase_error_rad, weights=None) -> dict:
    """Least squares of Delta phi_model-minus-measured = 2 pi f tau + b over runs.

    A mass channel that lags by tau makes the measured phase later by 2 pi f tau, so the
    model leads: Delta phi = +2 pi f tau.  Returns tau (s), b (rad) and the R^2 of the
    line.  (The intercept absorbs a frequency-independent phase error; a damping error
    adds a curved, resonance-shaped error instead of a line.)
    """
    f = np.asarray(frequencies_hz, dtype=float)
    p = np.unwrap(np.asarray(phase_error_rad, dtype=float))
    p = (p + math.pi) % (2 * math.pi) - math.pi
    w = np.ones_like(f) if weights is None else np.asarray(weights, dtype=float)
    A = np.column_stack([2 * math.pi * f, np.ones_like(f)])
    sw = np.sqrt(w)
    coef, *_ = np.linalg.lstsq(A * sw[:, None], p * sw, rcond=None)
    fit = A @ coef
    ss = float(np.sum(w * (p - np.average(p, weights=w)) ** 2))
    r2 = 1.0 - float(np.sum(w * (p - fit) ** 2)) / ss if ss > 0 else 0.0
    return {"delay_s": float(coef[0]), "intercept_rad": float(coef[1]), "r2": r2}
