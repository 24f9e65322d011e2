"""Benchmark: the seed-000 stepped-sine sweep in Drake against a plain scipy loop.

Case (seed 000, Experiment 1; ../shared/notes/seed-digest.md): m 11.2 kg, viscous
c 0.2 N s/mm, base 0.5 mm pk-pk, 4:26:2 Hz, sweep up.

Both run the same stepped-sine procedure (``qzs_drake.analyses.stepped_sine``: settle,
record whole periods sampled at the same times, steady-state check with back-off) and
the same analysis; only the simulation differs:

* Drake: ``harmonic_rig`` of the seed-000 RigModel (``build_rig_diagram``: ElementForces with the
  stack's implicit node, BodyPlant; RK5 by default);
* scipy: written here, independently of qzs_drake's physics and systems --
  ``solve_ivp(method="DOP853", rtol=1e-9)`` on the seed's equations, the seed's form of
  Almen-Laszlo, the massless node solved by Newton from the last split with a brentq
  fallback.

Checks: the two agree within 0.05 dB at every frequency (all three transmissibilities),
and the first-harmonic transmissibility is +3.4 dB at 4 Hz and -19.0 dB at 26 Hz (seed
digest, to its 0.1 dB rounding).  Target: Drake not slower than scipy.

    python benchmarks/sweep_seed000.py [--integrator runge_kutta5] [--accuracy 1e-7]
                                       [--repeat 3] [--no-reference] [--json]

``--json``: the results as one JSON document on stdout (the text report goes to stderr).

Two scipy runs: the issue's literal ``rtol=1e-9`` (solve_ivp's default atol 1e-6, which
for states of a few mm and mm/s is loose), and the same with ``atol=1e-8``, whose error
against a tight reference matches Drake's (the "equal accuracy" comparison).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from qzs_drake.analyses.rig_harmonic import SWEEP_ACCURACY, SWEEP_INTEGRATOR, SWEEP_MAX_STEP_S, harmonic_rig
from qzs_drake.analyses.stepped_sine import SweepSettings, stepped_sine_sweep
from qzs_drake.params.model_file import load_model

MASS_KG = 11.2
C_N_S_PER_M = 0.2e3  # 0.2 N s/mm
AMPLITUDE_M = 0.25e-3  # 0.5 mm pk-pk
FREQUENCIES_HZ = list(range(4, 27, 2))
GRAVITY_M_S2 = 9.81
AGREE_DB = 0.05
DIGEST_DB = {4.0: 3.4, 26.0: -19.0}  # first-harmonic, to 0.1 dB

# Seed geometry (seed digest): De 34.5 mm, Di 22.4 mm, t 0.5 mm, h/t 1.41, E 200 GPa.
DE_M, DI_M, T_M, H_M, E_PA = 34.5e-3, 22.4e-3, 0.5e-3, 1.41 * 0.5e-3, 200e9


def seed_force_coefficients(De, Di, t, E):
    """(C, M, N) of seed 000 Appendix E: P(d) = C d [(h - d)(h - d/2) M + N],
    C = E pi / a^2 (alpha/(alpha-1))^2, alpha = a/b, M = ((alpha+1)/(alpha-1) - 2/ln alpha) t,
    N = t^3 ln(alpha) / 6."""
    a, b = De / 2.0, Di / 2.0
    alpha = a / b
    C = E * math.pi / a ** 2 * (alpha / (alpha - 1.0)) ** 2
    M = ((alpha + 1.0) / (alpha - 1.0) - 2.0 / math.log(alpha)) * t
    N = t ** 3 * math.log(alpha) / 6.0
    return C, M, N


class ScipyStack:
    """m x'' = -m g + P1(x1 - x) + c (x_b' - x'), P1(x1 - x) = P2(x_b - x1) (seed 000 Figs. 5-6),
    written as D = x_b - x, u = x_b - x1 (bottom disk), P1(D - u) = P2(u)."""

    def __init__(self, h1=H_M, h2=H_M):
        self.C, self.M, self.N = seed_force_coefficients(DE_M, DI_M, T_M, E_PA)
        self.h = (h1, h2)
        self.u = None  # branch memory of the node

    def P(self, i, d):
        h = self.h[i]
        return self.C * d * ((h - d) * (h - 0.5 * d) * self.M + self.N)

    def dP(self, i, d):
        h = self.h[i]
        return self.C * ((h * h - 3.0 * h * d + 1.5 * d * d) * self.M + self.N)

    def node(self, D):
        """Bottom-disk deflection u with P1(D - u) = P2(u): Newton, brentq if it fails."""
        u = 0.5 * D if self.u is None else self.u
        for _ in range(30):
            g = self.P(0, D - u) - self.P(1, u)
            J = self.dP(0, D - u) + self.dP(1, u)
            if J <= 0.0:
                break
            step = g / J
            u += step
            if abs(step) < 1e-17:
                self.u = u
                return u
        span = abs(D) + 2.0 * max(self.h)
        u = brentq(lambda w: self.P(0, D - w) - self.P(1, w), -span, span, xtol=1e-17, rtol=4 * np.finfo(float).eps)
        self.u = u
        return u

    def equilibrium_x(self):
        """Static x with base at 0: P(D) = m g on the lowest stable branch (D from 0 up)."""
        W = MASS_KG * GRAVITY_M_S2
        Ds = np.linspace(0.0, 2.5 * sum(self.h), 20001)
        F = np.array([self.P(1, self.node(D)) for D in Ds])
        j = int(np.flatnonzero(F >= W)[0])
        self.u = None
        D = brentq(lambda D: self.P(1, self.node(D)) - W, Ds[j - 1], Ds[j], xtol=1e-16)
        return -D


class ScipyRig:
    """The HarmonicRig protocol over solve_ivp(DOP853): base acceleration -> mass acceleration."""

    input_name = "base_acc_m_s2"
    output_name = "mass_acc_m_s2"

    def __init__(self, rtol=1e-9, atol=None):
        self.model = ScipyStack()
        self.rtol, self.atol = rtol, atol
        self.t = 0.0
        self.y = None
        self.A = self.w = self.phi = 0.0
        self.rhs_calls = 0

    def initialize(self):
        self.y = np.array([self.model.equilibrium_x(), 0.0])
        self.t = 0.0

    def time_s(self):
        return self.t

    def set_excitation(self, frequency_hz, amplitude, phase_zero_time_s):
        self.A, self.w = amplitude, 2.0 * math.pi * frequency_hz
        self.phi = -self.w * phase_zero_time_s  # x_b = A sin(w t + phi)

    def base(self, t):
        arg = self.w * t + self.phi
        s, c = math.sin(arg), math.cos(arg)
        return self.A * s, self.A * self.w * c, -self.A * self.w * self.w * s

    def acceleration(self, t, x, v):
        xb, vb, _ = self.base(t)
        u = self.model.node(xb - x)
        return self.model.P(1, u) / MASS_KG - GRAVITY_M_S2 + C_N_S_PER_M / MASS_KG * (vb - v)

    def rhs(self, t, y):
        self.rhs_calls += 1
        return [y[1], self.acceleration(t, y[0], y[1])]

    def _solve(self, t_end, t_eval=None):
        kw = {} if self.atol is None else {"atol": self.atol}
        sol = solve_ivp(self.rhs, (self.t, t_end), self.y, method="DOP853", rtol=self.rtol,
                        t_eval=t_eval, **kw)
        if not sol.success:
            raise RuntimeError(f"solve_ivp failed at t = {self.t} s: {sol.message}")
        self.t, self.y = float(t_end), sol.y[:, -1].copy()
        return sol

    def advance_to(self, t_s):
        if t_s > self.t:
            self._solve(t_s)

    def sample(self, times_s):
        times_s = np.asarray(times_s, dtype=float)
        sol = self._solve(float(times_s[-1]), t_eval=times_s)
        u = np.array([self.base(t)[2] for t in times_s])
        y = np.array([self.acceleration(t, x, v) for t, x, v in zip(times_s, sol.y[0], sol.y[1])])
        return u, y


def drake_sweep(integrator, accuracy, settings, max_step_s=SWEEP_MAX_STEP_S):
    model = load_model("seed-000", mass_kg=MASS_KG, c_n_s_per_m=C_N_S_PER_M)
    d = model.stack.disks[0]
    # the shipped parameter set is the digest's geometry (the scipy model has it written out)
    assert abs(d.outer_diameter_m - DE_M) < 1e-12 and abs(d.cone_height_m - H_M) < 1e-12
    assert d.force_form == "seed" and abs(d.youngs_modulus_pa - E_PA) < 1.0
    assert sorted(e.TYPE for e in model.elements) == ["disk_stack", "viscous"]  # the scipy model's two forces
    t0 = time.process_time()
    rig = harmonic_rig(model, integrator=integrator, accuracy=accuracy, max_step_s=max_step_s)
    result = stepped_sine_sweep(rig, FREQUENCIES_HZ, AMPLITUDE_M, "up", settings)
    integ = rig.simulator.get_integrator()
    return result, time.process_time() - t0, integ.get_num_derivative_evaluations()


def scipy_sweep(settings, rtol=1e-9, atol=None):
    t0 = time.process_time()
    rig = ScipyRig(rtol=rtol, atol=atol)
    result = stepped_sine_sweep(rig, FREQUENCIES_HZ, AMPLITUDE_M, "up", settings)
    return result, time.process_time() - t0, rig.rhs_calls


KEYS = ("first_harmonic", "peak_to_peak", "rms")


def max_difference_db(a, b):
    """Max |dB difference| over the frequencies, per transmissibility kind."""
    return {k: max(abs(pa.transmissibility.as_dict()[k] - pb.transmissibility.as_dict()[k])
                   for pa, pb in zip(a.points, b.points)) for k in KEYS}


def _fmt(d, digits=4):
    return ", ".join(f"{k} {v:.{digits}f}" for k, v in d.items())


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--integrator", default=SWEEP_INTEGRATOR)
    ap.add_argument("--accuracy", type=float, default=SWEEP_ACCURACY)
    ap.add_argument("--max-step-s", type=float, default=SWEEP_MAX_STEP_S)
    ap.add_argument("--scipy-rtol", type=float, default=1e-9)
    ap.add_argument("--equal-accuracy-atol", type=float, default=1e-8,
                    help="atol of a second scipy run, chosen so that its error matches Drake's")
    ap.add_argument("--samples-per-period", type=int, default=SweepSettings().samples_per_period)
    ap.add_argument("--repeat", type=int, default=3, help="timed runs of each (best time reported)")
    ap.add_argument("--no-reference", action="store_true",
                    help="skip the tight scipy reference (rtol 1e-12, atol 1e-15) used to state each one's error")
    ap.add_argument("--json", action="store_true",
                    help="print the results as one JSON document on stdout (the text report on stderr)")
    args = ap.parse_args(argv)
    out = sys.stderr if args.json else sys.stdout

    def say(text=""):
        print(text, file=out)

    settings = SweepSettings(samples_per_period=args.samples_per_period)

    runs = {"drake": [], "scipy": [], "scipy_eq": []}
    for _ in range(max(1, args.repeat)):  # interleaved, so machine load hits all alike
        runs["drake"].append(drake_sweep(args.integrator, args.accuracy, settings, args.max_step_s))
        runs["scipy"].append(scipy_sweep(settings, args.scipy_rtol, None))
        runs["scipy_eq"].append(scipy_sweep(settings, args.scipy_rtol, args.equal_accuracy_atol))
    best = {k: min(v, key=lambda r: r[1]) for k, v in runs.items()}
    (drake, t_drake, evals), (plain, t_plain, calls) = best["drake"], best["scipy"]
    eq, t_eq, calls_eq = best["scipy_eq"]

    say(f"seed 000 sweep: m {MASS_KG} kg, c {C_N_S_PER_M / 1e3} N s/mm, {2e3 * AMPLITUDE_M} mm pk-pk, "
        f"{FREQUENCIES_HZ[0]}:{FREQUENCIES_HZ[-1]}:2 Hz up; settle {settings.settle_periods}, record "
        f"{settings.record_periods} periods at {settings.samples_per_period} samples/period, steady tolerance "
        f"{settings.steady_tolerance:g}")
    say(f"columns: Drake, scipy (rtol {args.scipy_rtol:g}, default atol), difference; dB")
    say(f"{'f Hz':>5} | {'Drake T1':>9} {'scipy T1':>9} {'dT1':>8} | {'Drake pp':>9} {'scipy pp':>9} {'dpp':>8} |"
        f" {'Drake rms':>9} {'scipy rms':>9} {'drms':>8} | periodic  periods")
    for pd, ps in zip(drake.points, plain.points):
        a, b = pd.transmissibility.as_dict(), ps.transmissibility.as_dict()
        cells = " | ".join(f"{a[k]:+9.4f} {b[k]:+9.4f} {a[k] - b[k]:+8.4f}" for k in KEYS)
        yes_no = ["yes" if p.periodic_at_forcing_period else "no" for p in (pd, ps)]
        per = f"{yes_no[0]:>3}/{yes_no[1]:<3}"
        say(f"{pd.frequency_hz:5.0f} | {cells} | {per}  {pd.periods_simulated:>3}/{ps.periods_simulated:<3}")

    say(f"\nCPU time (time.process_time: robust to other load on the machine), best of "
        f"{max(1, args.repeat)} interleaved runs, model set-up included:")
    say(f"  Drake {args.integrator}, accuracy {args.accuracy:g}, max step {args.max_step_s:g} s:  {t_drake:6.2f} s  "
        f"({evals} derivative evaluations, {sum(p.periods_simulated for p in drake.points)} periods)")
    say(f"  scipy DOP853 rtol {args.scipy_rtol:g}, default atol: {t_plain:6.2f} s  ({calls} rhs calls, "
        f"{sum(p.periods_simulated for p in plain.points)} periods)   Drake/scipy time {t_drake / t_plain:.2f}")
    say(f"  scipy DOP853 rtol {args.scipy_rtol:g}, atol {args.equal_accuracy_atol:g}:  {t_eq:6.2f} s  "
        f"({calls_eq} rhs calls, {sum(p.periods_simulated for p in eq.points)} periods)   "
        f"Drake/scipy time {t_drake / t_eq:.2f}")
    d_plain, d_eq = max_difference_db(drake, plain), max_difference_db(drake, eq)
    say(f"max |Drake - scipy (default atol)| dB: {_fmt(d_plain)}")
    say(f"max |Drake - scipy (atol {args.equal_accuracy_atol:g})| dB: {_fmt(d_eq)}")

    ok = True
    for name, diff in (("scipy (default atol)", d_plain), (f"scipy (atol {args.equal_accuracy_atol:g})", d_eq)):
        if max(diff.values()) > AGREE_DB:
            say(f"FAIL: Drake and {name} differ by more than {AGREE_DB} dB")
            ok = False
    for f, want in DIGEST_DB.items():
        for name, res in (("Drake", drake), ("scipy", plain)):
            got = next(p for p in res.points if p.frequency_hz == f).transmissibility.first_harmonic_db
            if abs(got - want) > 0.05 + 1e-9:
                say(f"FAIL: {name} first-harmonic transmissibility at {f:g} Hz is {got:+.3f} dB, digest {want:+.1f}")
                ok = False
    reference_errors = None
    if not args.no_reference:
        ref, t_ref, _ = scipy_sweep(settings, 1e-12, 1e-15)
        say(f"error against a scipy reference (rtol 1e-12, atol 1e-15; {t_ref:.1f} s), max over frequencies, dB:")
        for name, res in (("Drake", drake), ("scipy default atol", plain),
                          (f"scipy atol {args.equal_accuracy_atol:g}", eq)):
            say(f"  {name:>22}: {_fmt(max_difference_db(res, ref), 5)}")
        reference_errors = {name: max_difference_db(res, ref) for name, res in
                            (("drake", drake), ("scipy", plain), ("scipy_equal_accuracy", eq))}
    if t_drake > t_eq:
        say("NOTE: Drake was slower than scipy at equal accuracy in this run")
    say("OK" if ok else "FAILED")
    if args.json:
        doc = {
            "benchmark": "sweep_seed000",
            "case": {"mass_kg": MASS_KG, "c_n_s_per_mm": C_N_S_PER_M * 1e-3, "amplitude_mm_pk_pk": 2e3 * AMPLITUDE_M,
                     "frequencies_hz": FREQUENCIES_HZ, "direction": "up",
                     "settings": {"settle_periods": settings.settle_periods,
                                  "record_periods": settings.record_periods,
                                  "samples_per_period": settings.samples_per_period,
                                  "steady_tolerance": settings.steady_tolerance}},
            "repeat": max(1, args.repeat),
            "drake": {"cpu_s": t_drake, "cpu_s_runs": [r[1] for r in runs["drake"]],
                      "derivative_evaluations": evals, "periods": sum(p.periods_simulated for p in drake.points),
                      "integrator": args.integrator, "accuracy": args.accuracy, "max_step_s": args.max_step_s},
            "scipy": {"cpu_s": t_plain, "rhs_calls": calls, "rtol": args.scipy_rtol, "atol": None},
            "scipy_equal_accuracy": {"cpu_s": t_eq, "rhs_calls": calls_eq, "rtol": args.scipy_rtol,
                                     "atol": args.equal_accuracy_atol},
            "drake_over_scipy_time": t_drake / t_eq,
            "rows": [{"frequency_hz": pd.frequency_hz, "periodic_at_forcing_period": pd.periodic_at_forcing_period,
                      "periods_simulated": pd.periods_simulated, "drake_db": pd.transmissibility.as_dict(),
                      "scipy_db": ps.transmissibility.as_dict()} for pd, ps in zip(drake.points, plain.points)],
            "max_difference_db": {"scipy": d_plain, "scipy_equal_accuracy": d_eq},
            "reference_error_db": reference_errors,
            "ok": ok,
        }
        print(json.dumps(doc, indent=1))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
