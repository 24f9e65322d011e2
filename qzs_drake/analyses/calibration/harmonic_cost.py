"""Stepped-sine runs in the frequency domain: measured harmonics, their noise, and what harmonic
balance predicts for them (issue 17 point 1).

A steady-state run at f is, to the model, its periodic part: the mass channel's harmonics k f
(and j f / 2 where the record holds the f/2 family), driven by the base channel's harmonics.
Each run becomes an :class:`Observation`:

* the measured complex coefficients Y_k of the mass channel (``y(t) = Re sum Y_k exp(i k w_b t)``,
  t the record's own time, w_b = 2 pi f / nu, nu = 2 when the f/2 family is present), from the
  noise model's clean signal (mains lines and drift out: noise_model, run_input);
* the base motion's coefficients B_k (the measured base, displacement, every harmonic the
  record holds): the model is driven by what the shaker did, its distortion included;
* the standard deviation sigma of the real and the imaginary part of each Y_k, from the noise
  floor: the broadband part of the record (noise_model.Decomposition), sigma^2 = 2 s^2 / N for
  its variance s^2 over N samples (the least-squares coefficient's variance for white noise),
  the same for every line of a record: the weight the time domain's output error gives each
  line (:func:`line_sigma` says why not the local density near each line);
* the orders masked as hum's (run_input.mask_hum_on_harmonics) are not scored.

Harmonic balance (qzs_drake.analyses.hbm: :class:`MeasuredBaseBalance` is a
:class:`~qzs_drake.analyses.hbm.harmonic_balance.HarmonicBalance` driven by the measured base
instead of a pure sine) solves the model's periodic response to B_k, started on the measured
orbit, in about a millisecond per run; the mass sensor's gain and delay multiply each predicted
harmonic by g exp(-i k w_b tau).  The objective is

    S = sum_runs [ sum_k |P_k(theta) - Y_k|^2 / sigma_k^2  +  (N_r - 2 L_r) ]

(L_r lines scored, N_r samples): the first term is the measured harmonics' chi-square, the
second what the record's noise outside the lines adds to the time domain's output error, so
that S is on the scale of :class:`~qzs_drake.analyses.calibration.refit.OutputErrorCost` (a
model right up to the noise scores S ~ N, N the samples) and every threshold of the
selection keeps its meaning.  A run whose harmonic balance fails (no convergence, a stack
lifting off) is simulated by Drake instead (``fallback``): its prediction is the harmonic fit of
the time-domain steady state, and the report counts it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from qzs_drake.analyses.calibration.model_forces import MASS, sensor_delay_s, sensor_gain
from qzs_drake.analyses.calibration.refit import LeastSquaresRefit
from qzs_drake.analyses.calibration.simulation import OrbitStart, RunEngine, SimulationError
from qzs_drake.analyses.harmonics import harmonic_fit
from qzs_drake.analyses.hbm.harmonic_balance import HarmonicBalance, NewtonFailure, newton
from qzs_drake.analyses.hbm.network_model import NetworkModel
from qzs_drake.errors import InputError

NEWTON_TOL = 1e-10
NEWTON_ITERATIONS = 30
MIN_AFT_SAMPLES = 256  # friction's smoothed sgn turns within a few per cent of a period: sample it finely
MAX_LINE_HZ = 1000.0
RAMP = (0.25, 0.5, 0.75, 1.0)


def complex_to_real(c, H: int) -> np.ndarray:
    """Real HB coefficients [a0, a1, b1, ..., aH, bH] of ``Re sum_k c_k exp(i k tau)`` (k = 1..)."""
    out = np.zeros(2 * H + 1)
    c = np.asarray(c, dtype=complex)
    K = min(c.size, H)
    out[1:2 * K:2] = c[:K].real
    out[2:2 * K + 1:2] = -c[:K].imag
    return out


def real_to_complex(q) -> np.ndarray:
    """Complex c_k, k = 1..H, of real HB coefficients (inverse of :func:`complex_to_real`)."""
    q = np.asarray(q, dtype=float)
    return q[1::2] - 1j * q[2::2]


# ------------------------------------------------------------------ the measured lines
@dataclass(frozen=True)
class Observation:
    """One steady-state record (or a block of one) as its measured harmonics (SI).

    Lines are the orders j of the base frequency f / nu (nu = 1, or 2 with the f/2 family):
    ``base`` and ``relative`` hold orders 1..H (base displacement, relative motion z = x_b - x),
    ``orders`` the scored orders, ``measured`` the mass channel's coefficients there (m/s^2 or m)
    and ``sigma`` each one's noise (std of its real and of its imaginary part)."""

    file: str
    run_index: int
    frequency_hz: float
    quantity: str
    nu: int
    H: int
    base: np.ndarray
    relative: np.ndarray
    orders: np.ndarray
    measured: np.ndarray
    sigma: np.ndarray
    n_samples: int
    time_s: np.ndarray = field(repr=False)
    amplitude_mm_pk_pk: float | None = None
    block: str = ""  # "" for a whole record; "k/n" for a block of one
    span: tuple = (0, None)  # the record's samples it holds: [span[0], span[1])

    @property
    def base_frequency_hz(self) -> float:
        return self.frequency_hz / self.nu

    @property
    def lines(self) -> int:
        return int(self.orders.size)

    @property
    def offset(self) -> float:
        """What the record's noise outside the scored lines adds to the time domain's S."""
        return float(self.n_samples - 2 * self.lines)

    @property
    def label(self) -> str:
        return self.file if not self.block else f"{self.file} [block {self.block}]"

    def line_frequencies_hz(self) -> np.ndarray:
        return self.orders * self.base_frequency_hz


def line_sigma(broadband) -> float:
    """sigma (real or imaginary part) of every scored line of a record whose non-periodic part is
    ``broadband``: sqrt(2 s^2 / N), s^2 its variance, N its samples -- the least-squares line's
    variance for white noise, and the weight the time domain's output error gives every line
    (Parseval: sum_n e_n^2 / s^2 = sum_k |E_k|^2 / sigma^2 for a periodic e).

    Not the local noise density at each line (issue 17, measured on the linkage set): there the
    non-periodic part is the mass's response to the base's own broadband motion and the unmodelled
    ~30 Hz mode (8-80 Hz: 3-8 times the white level, above 100 Hz 0.01-0.1 times it).  Weighted by
    it, each run's first harmonic (90-99 % of the chi-square) counted by how much of that response
    sat near its frequency (clipped at 5 times white in three runs of four, 2.6 in the fourth), and
    the fit moved c off what the transmissibility and the waveform error judge: 4.58 dB against
    4.26 dB (4 runs), 3.80 against 3.09 (11 runs), and a worse leave-one-run-out error."""
    b = np.asarray(broadband, dtype=float)
    n = b.size
    if n == 0:
        return 0.0
    b = b - float(np.mean(b))
    return math.sqrt(2.0 * float(np.mean(b * b)) / n)


def _broadband(run, noise) -> np.ndarray:
    """The broadband part of a channel: what its noise model's fit leaves (noise_model.decompose)."""
    return np.asarray(run.mass, dtype=float) - noise.model - noise.mains - noise.drift


def observation_from_run(run, ri, index: int, sample_rate_hz: float, span=(0, None), block: str = "",
                         base_signal=None, mass_signal=None) -> Observation:
    """The Observation of a prepared run (run_input.RunInput), on the record's samples
    [span[0], span[1]) (default: all of it); ``base_signal``/``mass_signal``: the clean channels
    (default: the record's base without its sensor part, and ``ri.mass_target``)."""
    f = ri.frequency_hz
    mn = ri.mass_noise
    nu = 2 if 2 in (mn.subharmonic_denominators or ()) else 1
    K = ri.n_harmonics
    H = nu * K
    t = np.asarray(ri.time_s, dtype=float)
    base = np.asarray(run.base, dtype=float) - ri.base_noise.sensor if base_signal is None else base_signal
    mass = np.asarray(ri.mass_target, dtype=float) if mass_signal is None else mass_signal
    span = (int(span[0]), t.size if span[1] is None else int(span[1]))
    whole = span == (0, t.size)
    sel = slice(*span)
    t, base, mass = t[sel], base[sel], mass[sel]
    fb = f / nu
    if nu == 1 and whole:
        cb, cm = ri.base.coefficients.copy(), ri.mass.coefficients.copy()
    else:
        orders = tuple(range(1, H + 1))
        fit_b = harmonic_fit(t, base, fb, orders=orders)
        fit_m = harmonic_fit(t, mass, fb, orders=orders)
        cb = fit_b.amplitudes * np.exp(1j * fit_b.phases_rad)
        cm = fit_m.amplitudes * np.exp(1j * fit_m.phases_rad)
        for k in ri.masked_orders:  # hum's orders of f: zeroed (not scored below)
            if nu * k <= H:
                cb[nu * k - 1] = 0.0
                cm[nu * k - 1] = 0.0
    j = np.arange(1, H + 1)
    w = 2.0 * math.pi * fb
    if ri.quantity == "acceleration":
        base_disp = cb / (1j * j * w) ** 2
        rel = (cb - cm) / (1j * j * w) ** 2
    else:
        base_disp = cb
        rel = cb - cm
    masked = {nu * k for k in ri.masked_orders}
    mains = list(mn.mains_lines_hz or ()) + [nu * k * fb for k in ri.masked_orders]
    scored = np.array([o for o in j if o not in masked and o * fb < min(MAX_LINE_HZ, 0.45 * sample_rate_hz)
                       and not (o % nu and any(abs(o * fb - x) < 1.0 / max(t[-1] - t[0], 1e-9) for x in mains))])
    sig = np.full(scored.size, line_sigma(_broadband(run, mn)[sel]))
    return Observation(run.file, index, f, ri.quantity, nu, H, base_disp, rel, scored, cm[scored - 1], sig,
                       int(t.size), t, run.amplitude_mm_pk_pk, block, span)


STEADY_BLOCK_PERIODS = 4  # the steady-state test compares blocks of this many periods ...
STEADY_SIGMAS = 5.0  # ... a block is off the steady state when its first harmonic differs by this many sigmas ...
STEADY_RELATIVE = 0.005  # ... and by this share of the steady value
MAX_TRIM_SHARE = 0.5  # at most this share of a record is taken as start-up


def steady_state_start(run, ri, sample_rate_hz: float) -> int:
    """The first sample of the record's steady state: a start-up transient (the shaker's, or the
    rig's own free response) is trimmed by the data, not by a fixed time.  The record is cut into
    blocks of STEADY_BLOCK_PERIODS periods (fewer in a record of fewer than four such blocks);
    each block's first-harmonic transmissibility
    T_b = M_1 / B_1 (mass over base, joint fits with a mean) is compared with the median of the
    record's second half; the leading blocks that differ by more than STEADY_SIGMAS of their own
    noise and STEADY_RELATIVE of the steady value are trimmed (at most MAX_TRIM_SHARE of it)."""
    t = np.asarray(ri.time_s, dtype=float)
    f = ri.frequency_hz
    periods = int(math.floor((t[-1] - t[0]) * f + 1e-9))
    # blocks of STEADY_BLOCK_PERIODS periods, shorter (down to one) in a record of fewer than 4 such blocks
    per_block = max(1, min(STEADY_BLOCK_PERIODS, periods // 4))
    n_per = int(round(per_block * sample_rate_hz / f))
    n_blocks = t.size // max(n_per, 1)
    if n_blocks < 4 or n_per < 8:
        return 0
    base = np.asarray(run.base, dtype=float) - ri.base_noise.sensor
    mass = np.asarray(ri.mass_target, dtype=float)
    T, sd = [], []
    for b in range(n_blocks):
        sl = slice(b * n_per, (b + 1) * n_per)
        fb = harmonic_fit(t[sl], base[sl], f, orders=(1,))
        fm = harmonic_fit(t[sl], mass[sl], f, orders=(1,))
        B1 = fb.amplitudes[0] * np.exp(1j * fb.phases_rad[0])
        M1 = fm.amplitudes[0] * np.exp(1j * fm.phases_rad[0])
        T.append(M1 / B1 if abs(B1) > 0 else np.nan)
        noise = math.hypot(ri.mass_noise.broadband_rms, abs(M1 / B1) * ri.base_noise.broadband_rms if abs(B1) else 0.0)
        sd.append(noise * math.sqrt(2.0 / n_per) / max(abs(B1), 1e-300))
    T, sd = np.array(T), np.array(sd)
    ref_blocks = T[n_blocks // 2:]
    ref = complex(np.median(ref_blocks.real), np.median(ref_blocks.imag))
    first = 0
    for b in range(int(MAX_TRIM_SHARE * n_blocks)):
        if abs(T[b] - ref) > STEADY_SIGMAS * sd[b] + STEADY_RELATIVE * abs(ref):
            first = b + 1
        else:
            break
    return first * n_per


def observations_from_runs(runs, run_inputs, sample_rate_hz: float, trim: bool = True) -> list:
    """One Observation per run, in meta.json order, each on its steady state (steady_state_start)."""
    out = []
    for i, (run, ri) in enumerate(zip(runs, run_inputs)):
        first = steady_state_start(run, ri, sample_rate_hz) if trim else 0
        out.append(observation_from_run(run, ri, i, sample_rate_hz, (first, None)))
    return out


MIN_BLOCK_PERIODS = 4
MAX_BLOCKS = 4


def block_observations(run, ri, index: int, sample_rate_hz: float, first: int = 0, max_blocks: int = MAX_BLOCKS):
    """A record's steady state (from sample ``first``) cut into blocks of whole periods, one
    Observation each (block "k/n"): a single run's held-out data (cross_validation).  Fewer than two
    blocks of MIN_BLOCK_PERIODS periods (of f / 2 when the record holds the f/2 family): []."""
    t = np.asarray(ri.time_s, dtype=float)
    nu = 2 if 2 in (ri.mass_noise.subharmonic_denominators or ()) else 1
    fb = ri.frequency_hz / nu
    periods = int(math.floor((t[-1] - t[first]) * fb + 1e-9))
    n_blocks = min(int(max_blocks), periods // MIN_BLOCK_PERIODS)
    if n_blocks < 2:
        return []
    span = (periods // n_blocks) / fb
    out = []
    for k in range(n_blocks):
        i0 = int(np.searchsorted(t, t[first] + k * span - 1e-12))
        i1 = int(np.searchsorted(t, t[first] + (k + 1) * span - 1e-12))
        out.append(observation_from_run(run, ri, index, sample_rate_hz, (i0, i1), f"{k + 1}/{n_blocks}"))
    return out


# ------------------------------------------------------------------ harmonic balance on the measured base
class MeasuredBaseBalance(HarmonicBalance):
    """Harmonic balance driven by a measured periodic base motion (real coefficients ``base_real``
    of x_b in the base frequency's phase) instead of ``amplitude_m`` sin(nu tau); ``amplitude_m``
    only scales the unknowns.  Solved at a fixed frequency (the derivative in omega the
    continuation uses is not this excitation's)."""

    def set_base(self, base_real):
        self.base_real = np.asarray(base_real, dtype=float)
        b = self.basis
        self._xb = b.E @ self.base_real
        self._dxb = b.E_nabla @ self.base_real
        return self

    def excitation(self, omega, tau=None):
        wb = omega / self.subharmonic
        if tau is None:
            return self._xb, wb * self._dxb
        E = self.basis.synthesis(tau)
        return E @ self.base_real, wb * (E @ (self.basis.nabla @ self.base_real))


@dataclass
class HarmonicPrediction:
    """The model's mass-channel harmonics for one Observation (orders 1..H of f / nu, SI, the
    sensor's terms applied), the orbit's real coefficients, and how it was found."""

    observation: Observation
    coefficients: np.ndarray
    orbit: np.ndarray | None = None  # real HB coefficients (2 H + 1, bodies), m
    internal: np.ndarray | None = None  # (2 H + 1, s) of the internal states
    iterations: int = 0
    method: str = "harmonic_balance"  # or "time_domain" (the HB fallback)
    first_index: int = 0

    @property
    def file(self) -> str:
        return self.observation.file

    @property
    def scored(self) -> np.ndarray:
        return self.coefficients[self.observation.orders - 1]

    def first_harmonic(self) -> complex:
        """The coefficient at the forcing frequency f (order nu)."""
        return complex(self.coefficients[self.observation.nu - 1])

    @cached_property
    def values(self) -> np.ndarray:
        """The predicted periodic mass signal at the record's times (SI)."""
        o = self.observation
        w = 2.0 * math.pi * o.base_frequency_hz
        j = np.arange(1, self.coefficients.size + 1)
        return np.real(np.exp(1j * np.multiply.outer(o.time_s, j * w)) @ self.coefficients)

    def orbit_start(self, model):
        """The orbit as a simulation's start (simulation.OrbitStart; None for a time-domain fallback)."""
        if self.orbit is None:
            return None
        o = self.observation
        return OrbitStart(o.base_frequency_hz, np.asarray(self.orbit, dtype=float),
                          complex_to_real(o.base, o.H), None if self.internal is None else np.asarray(self.internal))

    def at(self, time_s) -> np.ndarray:
        o = self.observation
        w = 2.0 * math.pi * o.base_frequency_hz
        j = np.arange(1, self.coefficients.size + 1)
        return np.real(np.exp(1j * np.multiply.outer(np.asarray(time_s, dtype=float), j * w)) @ self.coefficients)


def aft_samples(H: int) -> int:
    return max(MIN_AFT_SAMPLES, 8 * H + 2)


def network_of(model) -> NetworkModel:
    """The harmonic-balance model of a RigModel (InputError as SimulationError: no model there)."""
    try:
        return NetworkModel(model)
    except InputError as exc:
        raise SimulationError(f"harmonic balance: {exc}") from None


def solve_observation(net: NetworkModel, obs: Observation, model) -> HarmonicPrediction:
    """Harmonic balance of ``net`` driven by ``obs``'s base, started on the measured orbit; if Newton
    fails there, from rest with the base ramped up (RAMP: natural continuation in the base's size).
    SimulationError when neither converges."""
    H, nu = obs.H, obs.nu
    w = 2.0 * math.pi * obs.frequency_hz
    amp = float(max(np.max(np.abs(obs.base)), 1e-9))
    hb = MeasuredBaseBalance(net, amp, n_harmonics=H, subharmonic=nu, omega_ref_rad_s=w,
                             n_samples=aft_samples(H))
    hb.set_base(complex_to_real(obs.base, H))
    k = model.body_index(MASS)
    try:
        q0 = np.asarray(net.static_state(), dtype=float)
    except InputError as exc:
        raise SimulationError(f"{obs.label}: {exc}") from None
    Q = np.zeros((hb.basis.size, net.n_dof))
    Q[0] = q0
    measured_x = complex_to_real(obs.base - obs.relative, H)
    Q[:, k] += measured_x  # the measured mass orbit (other bodies: at rest)
    Z = None
    if hb.s:
        Z = np.zeros((hb.basis.size, hb.s))
        Z[0] = net.static_internal_state()
    base_real = complex_to_real(obs.base, H)

    def fun(y):
        r, J, _ = hb.residual(y, 1.0)
        return r, J

    def solve(y0):
        with np.errstate(all="ignore"):
            return newton(fun, y0, tol=NEWTON_TOL, max_iterations=NEWTON_ITERATIONS)

    def ramped():
        Q0 = np.zeros_like(Q)
        Q0[0] = q0
        y, total = hb.unknowns(Q0, Z), 0
        for s in RAMP:
            hb.set_base(s * base_real)
            y, it = solve(y)
            total += it
        return y, total

    last = None
    for attempt in ("measured orbit", "ramp"):
        try:
            y, it = solve(hb.unknowns(Q, Z)) if attempt == "measured orbit" else ramped()
        except (NewtonFailure, ValueError, FloatingPointError, np.linalg.LinAlgError) as exc:
            last = exc
            continue
        Qs = hb.coefficients(y)
        if not np.all(np.isfinite(Qs)):
            last = "not finite"
            continue
        cx = real_to_complex(Qs[:, k])
        j = np.arange(1, H + 1)
        wb = w / nu
        c = cx * (1j * j * wb) ** 2 if obs.quantity == "acceleration" else cx
        delay, gain = sensor_delay_s(model), sensor_gain(model)
        c = c * gain * np.exp(-1j * j * wb * delay)
        return HarmonicPrediction(obs, c, Qs, hb.internal_coefficients(y) if hb.s else None, it)
    raise SimulationError(f"{obs.label}: harmonic balance did not converge ({last})")


# ------------------------------------------------------------------ the objective
class HarmonicCost(LeastSquaresRefit):
    """The frequency-domain output error of the stepped-sine runs (module docstring).

    The interface of :class:`~qzs_drake.analyses.calibration.refit.OutputErrorCost`:
    ``evaluate(models)`` -> [(S, predictions)], ``residual(predictions)``, ``refit``,
    ``n_samples``, ``run_statistics``; and ``subset(indices)``, the same objective on some
    observations (cross-validation).  ``fallback``: a callable (model, observation) ->
    HarmonicPrediction for a run whose harmonic balance fails (the Drake time domain), or None.
    """

    def __init__(self, observations, runs=None, run_inputs=None, fallback=None):
        self.observations = list(observations)
        self.runs = list(runs) if runs is not None else []
        self.run_inputs = list(run_inputs) if run_inputs is not None else []
        self.fallback = fallback
        self.n_samples = int(sum(o.n_samples for o in self.observations))
        self.offset = float(sum(o.offset for o in self.observations))
        self.evaluations = 0  # harmonic-balance solves
        self.fallbacks = 0  # time-domain ones (harmonic balance failed)

    @property
    def simulations(self) -> int:
        return self.evaluations + self.fallbacks

    def subset(self, indices) -> "HarmonicCost":
        idx = list(indices)
        out = HarmonicCost([self.observations[i] for i in idx], fallback=self.fallback)
        out._parent, out._parent_index = self, idx
        return out

    def windowed(self, window_s=None, run_in_s=None) -> "HarmonicCost":
        """The same objective (a steady state has no window to choose)."""
        return self

    def predict(self, model) -> list:
        """HarmonicPrediction (or the SimulationError) of ``model`` for every observation."""
        try:
            net = network_of(model)
        except SimulationError as exc:
            return [exc] * len(self.observations)
        out = []
        for obs in self.observations:
            self._count()
            try:
                p = solve_observation(net, obs, model)
            except SimulationError as exc:
                if self.fallback is None:
                    out.append(exc)
                    continue
                try:
                    p = self.fallback(model, obs)
                    self._count(fallback=True)
                except SimulationError as exc2:
                    out.append(exc2)
                    continue
            out.append(p)
        return out

    def _count(self, fallback=False):
        for c in (self, getattr(self, "_parent", None)):
            if c is None:
                continue
            if fallback:
                c.fallbacks += 1
            else:
                c.evaluations += 1

    def residual(self, predictions) -> np.ndarray:
        """(P - Y) / sigma of every scored line, real and imaginary parts, run after run."""
        parts = []
        for o, p in zip(self.observations, predictions):
            d = (p.scored - o.measured) / o.sigma
            parts += [d.real, d.imag]
        return np.concatenate(parts) if parts else np.zeros(0)

    def observation_S(self, predictions) -> list:
        """Per observation: its S (chi-square of its lines plus its offset)."""
        out = []
        for o, p in zip(self.observations, predictions):
            d = (p.scored - o.measured) / o.sigma
            out.append(float(np.sum(d.real ** 2 + d.imag ** 2)) + o.offset)
        return out

    def run_statistics(self, predictions) -> list:
        return [(s, o.n_samples) for s, o in zip(self.observation_S(predictions), self.observations)]

    def evaluate(self, specs, strict: bool = False):
        out = []
        for spec in specs:
            if isinstance(spec, SimulationError):
                if strict:
                    raise spec
                out.append((math.inf, spec))
                continue
            preds = self.predict(spec)
            failed = [p for p in preds if isinstance(p, SimulationError)]
            if failed:
                if strict:
                    raise failed[0]
                out.append((math.inf, failed[0]))
                continue
            r = self.residual(preds)
            S = float(r @ r) + self.offset
            out.append((S, preds) if math.isfinite(S)
                       else (math.inf, SimulationError("harmonic balance: S not finite")))
        return out

    def evaluation_count(self) -> int:
        return self.simulations


class TimeDomainFallback:
    """The Drake time domain for a run whose harmonic balance fails: the run's simulation
    (simulation.RunEngine, its run-in into the steady state), harmonic-fitted on the observation's
    samples.  One engine per run, in this process."""

    def __init__(self, run_inputs, accuracy: float):
        self.run_inputs = list(run_inputs)
        self.accuracy = accuracy
        self.engines = {}

    def __call__(self, model, obs: Observation) -> HarmonicPrediction:
        engine = self.engines.get(obs.run_index)
        if engine is None:
            engine = self.engines[obs.run_index] = RunEngine(self.run_inputs[obs.run_index])
        p = engine.simulate(model, self.accuracy)
        i0, i1 = obs.span
        values = np.asarray(p.values, dtype=float)[i0:i1]
        fit = harmonic_fit(obs.time_s, values, obs.base_frequency_hz, orders=tuple(range(1, obs.H + 1)))
        return HarmonicPrediction(obs, fit.amplitudes * np.exp(1j * fit.phases_rad), None, None, 0, "time_domain")
