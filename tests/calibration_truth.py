"""A truth simulator for the calibration tests, independent of the model under test.

Nothing here imports qzs_drake: the force law, the node solve, the friction laws and the
integrator are written again, in plain numpy, from their sources:

* coned disk: DIN EN 16983 (ex DIN 2092), disk without contact flats,
      F = 4E/(1-nu^2) t^4/(K1 De^2) (s/t) [(h0/t - s/t)(h0/t - s/(2t)) + 1],
      K1 = (1/pi) ((d-1)/d)^2 / ((d+1)/(d-1) - 2/ln d),  d = De/Di;
* series stack: massless node, P_top(D - u) = P_bottom(u), Newton on u, warm-started;
* edge friction: DIN EN 16984, F_R = F / (1 - w sgn(dD/dt)) (loading F/(1-w), unloading F/(1+w));
* Coulomb: mu m g sgn(dD/dt); quadratic: c2 dD/dt |dD/dt|; viscous c dD/dt; friction
  between the mass and the ground: -F_a sgn(dx/dt) on the mass's own velocity;
  a spring declared linear may really be k D + k3 D^3 (a hardening spring);
  sgn is regularised with the truth's own velocity scale (0.5 mm/s, half the model's
  default): the model under test never has exactly the truth's friction law.
* integration: classical fixed-step RK4, all runs of a measurement at once (vectorised),
  two sub-steps per sample, from rest at the static equilibrium, with a smooth ramp-in
  and several seconds of settling before the record starts.

The measured signals carry what a rig gives: the shaker does not obey the command (its
gain is off by a few per cent and it adds 2nd and 3rd harmonics to the base
acceleration), sensors add white noise (and, when asked, mains hum at 50 Hz with its
3rd harmonic, and a slow drift), the record starts at an arbitrary time, a sensor delay
(if any) skews the mass channel and a sensor gain (if any) scales it.  ``write_measurement`` writes a
qzs-measurement/1 folder exactly as the contract describes it.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

G = 9.81


@dataclass(frozen=True)
class Disk:
    De_mm: float
    Di_mm: float
    t_mm: float
    h0_mm: float
    E_gpa: float = 200.0
    nu: float = 0.3

    def coefficients(self):
        """(A, B, h0) in SI for F(s) = A s (h0 - s)(h0 - s/2) + B s (DIN EN 16983 expanded)."""
        d = self.De_mm / self.Di_mm
        k1 = (1.0 / math.pi) * ((d - 1.0) / d) ** 2 / ((d + 1.0) / (d - 1.0) - 2.0 / math.log(d))
        E, t, De, h0 = self.E_gpa * 1e9, self.t_mm * 1e-3, self.De_mm * 1e-3, self.h0_mm * 1e-3
        pre = 4.0 * E / (1.0 - self.nu ** 2) * t ** 4 / (k1 * De ** 2)
        # pre * (s/t) [ (h0-s)(h0-s/2)/t^2 + 1 ]
        return pre / t ** 3, pre / t, h0

    def meta(self):
        return {"outer_diameter_mm": self.De_mm, "inner_diameter_mm": self.Di_mm, "thickness_mm": self.t_mm,
                "cone_height_mm": self.h0_mm, "youngs_modulus_gpa": self.E_gpa, "poisson_ratio": self.nu}


def disk_force(disk: Disk, s):
    A, B, h = disk.coefficients()
    return A * s * (h - s) * (h - 0.5 * s) + B * s


def disk_stiffness(disk: Disk, s):
    A, B, h = disk.coefficients()
    return A * (h * h - 3.0 * h * s + 1.5 * s * s) + B


class Spring:
    """Elastic force of the stack (or a linear spring) as a function of compression D (m)."""

    def __init__(self, disks=None, k_n_per_m=None, k3_n_per_m3=0.0):
        self.disks = tuple(disks) if disks else None
        self.k = k_n_per_m
        self.k3 = k3_n_per_m3
        self.u = None  # node state (bottom-disk deflection), warm start
        if self.disks:
            self.coeffs = [d.coefficients() for d in self.disks]
            self.identical = len(set(self.disks)) == 1

    def _p(self, i, s):
        A, B, h = self.coeffs[i]
        return A * s * (h - s) * (h - 0.5 * s) + B * s

    def _k(self, i, s):
        A, B, h = self.coeffs[i]
        return A * (h * h - 3.0 * h * s + 1.5 * s * s) + B

    def force(self, D):
        if self.k is not None:
            return self.k * D + self.k3 * D ** 3
        n = len(self.disks)
        if n == 1:
            return self._p(0, D)
        if self.identical:
            # identical disks in series, both on their stable branch: equal split (exact)
            return self._p(0, D / n)
        if n != 2:
            raise NotImplementedError("truth: non-identical stacks of more than two disks")
        u = 0.5 * D if self.u is None or np.shape(self.u) != np.shape(D) else self.u
        for _ in range(40 if self.u is None else 3):
            g = self._p(0, D - u) - self._p(1, u)
            u = u + g / (self._k(0, D - u) + self._k(1, u))
        self.u = u
        return self._p(1, u)

    def static_curve(self, D):
        """Force at each D of an increasing path (the node tracked along it)."""
        out = np.empty_like(D)
        self.u = None
        for i, d in enumerate(D):
            out[i] = self.force(np.array([d]))[0]
        self.u = None
        return out

    def equilibrium(self, load_n):
        """Smallest compression carrying ``load_n`` (bisection on the tracked loading path)."""
        if self.k is not None and not self.k3:
            return load_n / self.k
        if self.k is not None:  # k D + k3 D^3 = load: the one real root (monotone), bisection
            lo, hi = 0.0, load_n / self.k
            for _ in range(200):
                mid = 0.5 * (lo + hi)
                lo, hi = (mid, hi) if self.force(mid) < load_n else (lo, mid)
            return 0.5 * (lo + hi)
        D = np.linspace(0.0, 0.02, 4001)
        F = self.static_curve(D)
        i = int(np.argmax(F >= load_n))
        if F[i] < load_n:
            raise ValueError(f"truth: the stack cannot carry {load_n} N")
        lo, hi = D[i - 1], D[i]
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            self.u = None
            if self.force(np.array([mid]))[0] < load_n:
                lo = mid
            else:
                hi = mid
        self.u = None
        return 0.5 * (lo + hi)


@dataclass(frozen=True)
class TruthRig:
    """What the rig really is.  SI unless named otherwise."""

    mass_kg: float
    disks: tuple = ()
    k_n_per_mm: float | None = None
    c_n_s_per_mm: float = 0.0
    mu_coulomb: float = 0.0  # friction force mu m g
    w_edge: float = 0.0  # DIN EN 16984 edge friction factor
    c2_n_s2_per_m2: float = 0.0
    delay_s: float = 0.0  # the mass channel lags the base channel
    friction_velocity_m_s: float = 5e-4
    friction_abs_n: float = 0.0  # friction between the mass and the ground, on the mass velocity
    k3_n_per_mm3: float = 0.0  # cubic term of a spring declared linear
    sensor_gain: float = 1.0  # the mass channel reads this factor times the truth

    def spring(self):
        if self.k_n_per_mm is not None:
            return Spring(k_n_per_m=self.k_n_per_mm * 1e3, k3_n_per_m3=self.k3_n_per_mm3 * 1e9)
        return Spring(disks=self.disks)


@dataclass(frozen=True)
class Rig:
    """Sensors and shaker: how the truth is seen.

    Accelerometer noise 0.004 m/s^2 rms (white, about 0.4 mg: a general-purpose ICP or a
    good MEMS sensor over a 500 Hz band), laser displacement noise 0.5 um rms; the shaker's
    fundamental is off the command by 3 % rms, and its 2nd and 3rd harmonics are 5 % and
    3 % of the fundamental's acceleration (+-20 %, random phases).
    """

    quantity: str = "acceleration"  # or "displacement"
    acc_noise_m_s2: float = 0.004
    disp_noise_mm: float = 0.0005
    distortion: tuple = ((2, 0.05), (3, 0.03))  # (order, amplitude relative to the fundamental's acceleration)
    gain_error_rms: float = 0.03
    mains_m_s2: float = 0.0  # 50 Hz hum amplitude on both acceleration channels (plus a 150 Hz line, 40 %)
    drift_m_s2: float = 0.0  # slow drift of both acceleration channels (a random cubic over the record)
    sample_rate_hz: float = 1000.0
    record_s: float = 2.0
    settle_s: float = 2.0
    substeps: int = 2


@dataclass
class Case:
    """A measurement to generate: the truth, what meta.json declares, and the runs."""

    name: str
    truth: TruthRig
    rig: Rig
    declared_mass_kg: float
    declared_disks: tuple = ()
    declared_k_n_per_mm: float | None = None
    declared_damping: dict = field(default_factory=lambda: {"model": "viscous", "c_n_s_per_mm": 0.15})
    frequencies_hz: tuple = (4.0, 6.0, 9.0, 13.0, 18.0, 26.0)
    amplitude_mm_pk_pk: float = 0.2
    static_test: bool = False
    static_noise_n: float = 0.3
    static_zero_offset_mm: float = 0.0
    seed: int = 1


# ------------------------------------------------------------------ dynamics
def _base_motion(t, A, w, phase, harm, ramp_s):
    """Base x, v, a (m, m/s, m/s^2) at times t (R, ...): ramped sum of harmonics.

    harm: list of (order k, relative acceleration amplitude d_k, phase phi_k) arrays (R,).
    The displacement amplitude of order k is A d_k / k^2, so its acceleration is d_k times
    the fundamental's.
    """
    s = A * np.sin(w * t + phase)
    sd = A * w * np.cos(w * t + phase)
    sdd = -A * w * w * np.sin(w * t + phase)
    for k, d, ph in harm:
        Ak = A * d / k ** 2
        s = s + Ak * np.sin(k * w * t + ph)
        sd = sd + Ak * k * w * np.cos(k * w * t + ph)
        sdd = sdd - Ak * (k * w) ** 2 * np.sin(k * w * t + ph)
    if np.all(t >= ramp_s):
        return s, sd, sdd
    tc = np.minimum(t, ramp_s)
    on = t < ramp_s
    r = np.where(on, 0.5 * (1.0 - np.cos(math.pi * tc / ramp_s)), 1.0)
    rd = np.where(on, 0.5 * math.pi / ramp_s * np.sin(math.pi * tc / ramp_s), 0.0)
    rdd = np.where(on, 0.5 * (math.pi / ramp_s) ** 2 * np.cos(math.pi * tc / ramp_s), 0.0)
    return r * s, rd * s + r * sd, rdd * s + 2.0 * rd * sd + r * sdd


def simulate(case: Case):
    """Simulate every run of ``case`` at once.  Returns a list of dicts of measured arrays."""
    truth, rig = case.truth, case.rig
    rng = np.random.default_rng(case.seed)
    R = len(case.frequencies_hz)
    f = np.array(case.frequencies_hz, dtype=float)
    w = 2.0 * math.pi * f
    A = 0.5 * case.amplitude_mm_pk_pk * 1e-3 * (1.0 + rig.gain_error_rms * rng.standard_normal(R))
    phase = rng.uniform(0, 2 * math.pi, R)
    harm = [(k, d * (1.0 + 0.2 * rng.standard_normal(R)), rng.uniform(0, 2 * math.pi, R)) for k, d in rig.distortion]
    m = truth.mass_kg
    spring = truth.spring()
    D0 = spring.equilibrium(m * G)
    spring.u = None
    c = truth.c_n_s_per_mm * 1e3
    Fc = truth.mu_coulomb * m * G
    vt = truth.friction_velocity_m_s

    fs = rig.sample_rate_hz
    n_rec = int(round(rig.record_s * fs))
    n_sub = rig.substeps
    h = 1.0 / (fs * n_sub)
    delay_steps = int(round(truth.delay_s / h))
    if abs(delay_steps * h - truth.delay_s) > 1e-12:
        raise ValueError("truth: delay_s must be a multiple of the sub-step")
    n_settle = int(round(rig.settle_s * fs)) * n_sub
    n_total = n_settle + n_rec * n_sub
    # base motion on the half-step grid (RK4 stage times), precomputed
    t_half = 0.5 * h * np.arange(2 * n_total + 1)
    xb_h, vb_h, _ = _base_motion(t_half[:, None], A, w, phase, harm, 1.0)
    c2, w_edge = truth.c2_n_s2_per_m2, truth.w_edge
    Fa = truth.friction_abs_n

    def accel(j, x, v):
        D = xb_h[j] - x
        Dd = vb_h[j] - v
        F = spring.force(D)
        Ff = c * Dd
        if Fc or w_edge:
            sgn = np.tanh(Dd / vt)
            if Fc:
                Ff = Ff + Fc * sgn
            if w_edge:
                Ff = Ff + F * (1.0 / (1.0 - w_edge * sgn) - 1.0)
        if c2:
            Ff = Ff + c2 * Dd * np.abs(Dd)
        if Fa:
            Ff = Ff - Fa * np.tanh(v / vt)
        return (F + Ff) * (1.0 / m) - G

    x = np.full(R, -D0)
    v = np.zeros(R)
    keep_from = n_settle - delay_steps - 1
    acc_fine = np.empty((n_total + 1 - keep_from, R))
    x_fine = np.empty_like(acc_fine)
    hh = 0.5 * h
    for i in range(n_total + 1):
        a1 = accel(2 * i, x, v)
        if i >= keep_from:
            acc_fine[i - keep_from] = a1
            x_fine[i - keep_from] = x
        if i == n_total:
            break
        v2 = v + hh * a1
        a2 = accel(2 * i + 1, x + hh * v, v2)
        v3 = v + hh * a2
        a3 = accel(2 * i + 1, x + hh * v2, v3)
        v4 = v + h * a3
        a4 = accel(2 * i + 2, x + h * v3, v4)
        x = x + (h / 6.0) * (v + 2.0 * v2 + 2.0 * v3 + v4)
        v = v + (h / 6.0) * (a1 + 2.0 * a2 + 2.0 * a3 + a4)
    if not np.all(np.isfinite(x)):
        raise FloatingPointError("truth: integration diverged")
    idx = n_settle - keep_from + n_sub * np.arange(n_rec)  # fine index of record samples
    t_rec = (n_settle + n_sub * np.arange(n_rec)) * h
    xb, vb, ab = _base_motion(t_rec[:, None], A, w, phase, harm, 1.0)
    runs = []
    for r in range(R):
        t0 = float(rng.uniform(0.0, 100.0))
        rec = {"time_s": np.round(t0 + t_rec - t_rec[0], 9), "frequency_hz": float(f[r]),
               "true_base_acc_m_s2": ab[:, r], "true_mass_acc_m_s2": acc_fine[idx, r]}
        mass_acc = acc_fine[idx - delay_steps, r] * truth.sensor_gain
        mass_x = x_fine[idx - delay_steps, r] * truth.sensor_gain
        # clean_mass: the mass channel without its sensor noise (delay included), file units
        if rig.quantity == "acceleration":
            sensor = [np.zeros(n_rec), np.zeros(n_rec)]
            tt = rec["time_s"]
            for ch in range(2):
                if rig.mains_m_s2:
                    ph = rng.uniform(0, 2 * math.pi, 2)
                    sensor[ch] += rig.mains_m_s2 * (np.sin(2 * math.pi * 50.0 * tt + ph[0])
                                                    + 0.4 * np.sin(2 * math.pi * 150.0 * tt + ph[1]))
                if rig.drift_m_s2:
                    x = np.linspace(-1.0, 1.0, n_rec)
                    sensor[ch] += rig.drift_m_s2 * np.polynomial.polynomial.polyval(x, rng.uniform(-1, 1, 4))
            rec["base_acc_m_s2"] = ab[:, r] + sensor[0] + rig.acc_noise_m_s2 * rng.standard_normal(n_rec)
            rec["clean_mass"] = mass_acc + sensor[1]  # without the broadband noise: the floor's reference
            rec["mass_acc_m_s2"] = rec["clean_mass"] + rig.acc_noise_m_s2 * rng.standard_normal(n_rec)
            rec["model_mass"] = mass_acc  # what a perfect model of the rig predicts
        else:
            rec["base_disp_mm"] = 1e3 * xb[:, r] + 3.0 + rig.disp_noise_mm * rng.standard_normal(n_rec)
            rec["clean_mass"] = 1e3 * mass_x + 7.5
            rec["mass_disp_mm"] = rec["clean_mass"] + rig.disp_noise_mm * rng.standard_normal(n_rec)
        runs.append(rec)
    return runs


def static_curve(case: Case, n_points: int = 24):
    """Truth static test: loading 0 -> D_max, then unloading, DIN EN 16984 edge friction."""
    truth = case.truth
    spring = truth.spring()
    if truth.disks:
        D_max = 1.25e-3 * sum(d.h0_mm for d in truth.disks)  # past flat
    else:  # a spring declared linear: three times its static compression
        D_max = 3.0 * spring.equilibrium(truth.mass_kg * G)
    up = np.linspace(0.0, D_max, n_points)
    down = up[::-1]
    F_up = spring.static_curve(up) / (1.0 - truth.w_edge)
    F_down = spring.static_curve(down) / (1.0 + truth.w_edge)
    rng = np.random.default_rng(case.seed + 100)
    D = np.concatenate([up, down])
    F = np.concatenate([F_up, F_down]) + case.static_noise_n * rng.standard_normal(2 * n_points)
    F[0] = F[-1] = 0.0
    return 1e3 * D + case.static_zero_offset_mm, F


# -------------------------------------------------------------------- files
def write_measurement(case: Case, folder):
    """Write the case as a qzs-measurement/1 folder; returns (folder, runs) with the clean signals."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    runs = simulate(case)
    meta = {"format": "qzs-measurement/1",
            "description": f"synthetic truth case {case.name!r} (tests/calibration_truth.py)",
            "sample_rate_hz": case.rig.sample_rate_hz, "mass_kg": case.declared_mass_kg, "gravity_m_s2": G}
    if case.declared_k_n_per_mm is not None:
        meta["spring"] = {"model": "linear", "k_n_per_mm": case.declared_k_n_per_mm}
    else:
        meta["stack"] = {"arrangement": "series", "springs": [d.meta() for d in case.declared_disks]}
    meta["declared_damping"] = case.declared_damping
    meta["runs"] = []
    for rec in runs:
        name = f"sine_{int(round(rec['frequency_hz'] * 10)):04d}dHz.csv"
        cols = ["time_s"] + (["base_acc_m_s2", "mass_acc_m_s2"] if case.rig.quantity == "acceleration"
                             else ["base_disp_mm", "mass_disp_mm"])
        data = np.column_stack([rec[c] for c in cols])
        fmt = ["%.6f"] + ["%.7g"] * (len(cols) - 1)
        np.savetxt(folder / name, data, delimiter=",", header=",".join(cols), comments="", fmt=fmt)
        rec["file"] = name
        meta["runs"].append({"file": name, "excitation": {"kind": "sine", "frequency_hz": rec["frequency_hz"],
                                                          "amplitude_mm_pk_pk": case.amplitude_mm_pk_pk}})
    if case.static_test:
        D, F = static_curve(case)
        np.savetxt(folder / "static.csv", np.column_stack([D, F]), delimiter=",",
                   header="deflection_mm,force_n", comments="", fmt=["%.5f", "%.4f"])
        meta["static_test"] = {"file": "static.csv", "note": "synthetic, loading then unloading"}
    (folder / "meta.json").write_text(json.dumps(meta, indent=2) + "\n")
    return folder, runs


def noise_floor_nrmse(runs, quantity: str) -> float:
    """Mean over runs of the NRMSE of the noise-free truth against the measurement: the
    floor a perfect model reaches (computed from the truth, not by the code under test)."""
    col = "mass_acc_m_s2" if quantity == "acceleration" else "mass_disp_mm"
    out = []
    for rec in runs:
        y = rec[col]
        clean = rec.get("model_mass", rec["clean_mass"])
        if quantity == "displacement":
            d = (clean - clean.mean()) - (y - y.mean())
        else:
            d = clean - y
        out.append(np.sqrt(np.mean(d ** 2)) / np.sqrt(np.mean((y - y.mean()) ** 2)))
    return float(np.mean(out))


# -------------------------------------------------------------------- cases
NOMINAL_DISK = Disk(34.5, 22.4, 0.5, 0.65, 200.0, 0.3)
NOMINAL_STACK = (NOMINAL_DISK, NOMINAL_DISK)
STACK_MASS_KG = 11.0
C_TRUE = 0.15  # N s/mm
LINEAR_K = 1.19  # N/mm (the contract's example)
LINEAR_MASS_KG = 1.0


def _stack_case(name, truth_changes=None, declared_damping=None, **kw):
    truth = TruthRig(mass_kg=STACK_MASS_KG, disks=NOMINAL_STACK, c_n_s_per_mm=C_TRUE)
    if truth_changes:
        truth = replace(truth, **truth_changes)
    return Case(name, truth, kw.pop("rig", Rig()), STACK_MASS_KG, declared_disks=NOMINAL_STACK,
                declared_damping=declared_damping or {"model": "viscous", "c_n_s_per_mm": C_TRUE}, **kw)


def _linear_case(name, truth_changes=None, declared_c=0.006, **kw):
    truth = TruthRig(mass_kg=LINEAR_MASS_KG, k_n_per_mm=LINEAR_K, c_n_s_per_mm=declared_c)
    if truth_changes:
        truth = replace(truth, **truth_changes)
    # lightly damped (2 m / c = 0.33 s): a longer settling time than the stack's (0.15 s)
    rig = replace(kw.pop("rig", Rig()), settle_s=3.0)
    return Case(name, truth, rig, LINEAR_MASS_KG, declared_k_n_per_mm=LINEAR_K,
                declared_damping={"model": "viscous", "c_n_s_per_mm": declared_c}, **kw)


def cases():
    """Every test case by name: the truth parameter that the calibration must find."""
    return {
        "none": _stack_case("none"),
        "c_wrong": _stack_case("c_wrong", declared_damping={"model": "viscous", "c_n_s_per_mm": C_TRUE / 2}),
        "coulomb_friction": _stack_case("coulomb_friction", {"mu_coulomb": 0.01},
                                        rig=Rig(quantity="displacement"), static_test=True),
        "spring_edge_friction": _stack_case("spring_edge_friction", {"w_edge": 0.02}, static_test=True),
        "quadratic_damping": _linear_case("quadratic_damping", {"c2_n_s2_per_m2": 40.0},
                                          rig=Rig(quantity="displacement")),
        "mass_offset": _stack_case("mass_offset", {"mass_kg": STACK_MASS_KG + 0.5}, static_test=True),
        "spring_mismatch": _stack_case(
            "spring_mismatch", {"disks": (NOMINAL_DISK, replace(NOMINAL_DISK, h0_mm=0.60))}, static_test=True),
        "sensor_delay": _linear_case("sensor_delay", {"delay_s": 0.0015}),
    }


def effect_cases():
    """Cases for the effects and records of issue 7 (tests/test_calibration_effects.py)."""
    hum = Rig(mains_m_s2=0.05, drift_m_s2=0.03)
    return {
        # friction between the mass and the ground, driven below resonance (f_n 5.5 Hz): the mass
        # follows the base, so a relative damper sees almost no motion while a ground-fixed one
        # sees the whole base velocity
        "absolute_friction": _linear_case("absolute_friction", {"friction_abs_n": 0.03},
                                          frequencies_hz=(1.5, 2.0, 2.5, 3.0, 4.0), amplitude_mm_pk_pk=2.0),
        "sensor_gain": _linear_case("sensor_gain", {"sensor_gain": 1.08}),
        # nothing undeclared, but 50 Hz hum (and its 150 Hz line) and drift on both channels
        "mains_hum": _stack_case("mains_hum", rig=hum),
        # one run only: Coulomb friction in the stack
        "single_run": _stack_case("single_run", {"mu_coulomb": 0.01}, frequencies_hz=(9.0,),
                                  rig=Rig(record_s=3.0)),
        "qzs_mass_offset": qzs_mass_offset_case(),
        # a hardening spring declared linear, seen in the dynamics alone (no static test): 2 mm pk-pk
        # around the resonance, so that the orbit spans enough of the force law to bend it
        # friction on the ground, a declared c half the truth's, 50 Hz hum (and 150 Hz) and drift on both
        # channels: 50 Hz falls on forcing harmonics of the 2, 5 and 10 Hz runs, where only the other
        # runs can tell hum from response; the base's drift, left in, drives the model with a false motion
        "ground_friction_hum_drift": _linear_case(
            "ground_friction_hum_drift", {"friction_abs_n": 0.25, "c_n_s_per_mm": 0.012}, declared_c=0.006,
            rig=Rig(mains_m_s2=0.05, drift_m_s2=0.03), frequencies_hz=(2.0, 3.0, 4.0, 5.0, 7.0, 10.0),
            amplitude_mm_pk_pk=2.0),
        "nonlinear_stiffness": _linear_case("nonlinear_stiffness", {"k3_n_per_mm3": 0.003}, amplitude_mm_pk_pk=2.0,
                                            frequencies_hz=(3.0, 4.5, 5.5, 6.5, 8.0, 11.0)),
    }


# A geometry unlike the seed's (h0/t = 1.40, just under sqrt(2): a near-flat disk whose
# minimum stiffness, at s = h0, is 3.46 N/mm against 26.2 N/mm for the seed disk).
QZS_DISK = Disk(40.0, 20.4, 0.6, 0.84, 200.0, 0.3)


def qzs_flat_mass_kg(disk: Disk = QZS_DISK) -> float:
    """The mass (kg) a stack of identical disks carries at the disk's minimum stiffness (s = h0)."""
    A, B, h = disk.coefficients()
    return disk_force(disk, h) / G


def qzs_mass_offset_case() -> Case:
    """Issue 7's miss: an undeclared 0.6 kg at a quasi-zero-stiffness operating point.  The
    declared 14.8 kg sits on the flat (f_n 1.9 Hz); the truth's 15.4 kg is 0.6 kg past it (f_n
    6.8 Hz), so the runs at 13 Hz lie near the 2:1 parametric resonance of the softened spring.
    A quiet accelerometer (0.002 m/s^2 rms) puts the floor near NRMSE 0.012."""
    m_flat = qzs_flat_mass_kg()
    declared = round(m_flat, 1)
    truth = TruthRig(mass_kg=declared + 0.6, disks=(QZS_DISK, QZS_DISK), c_n_s_per_mm=C_TRUE)
    return Case("qzs_mass_offset", truth, Rig(acc_noise_m_s2=0.002), declared,
                declared_disks=(QZS_DISK, QZS_DISK), declared_damping={"model": "viscous", "c_n_s_per_mm": C_TRUE})
