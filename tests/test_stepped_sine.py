"""Stepped-sine sweeps: procedure (on analytic rigs), a linear Drake rig against the exact
base-excitation transmissibility, the disk stack against its linearisation and the seed
digest, and the jump (up/down hysteresis) of the nonlinear resonance."""

import cmath
import math

import numpy as np
import pytest
from pydrake.systems.framework import DiagramBuilder, LeafSystem

from qzs_drake.analyses.rig_harmonic import harmonic_rig
from qzs_drake.analyses.stepped_sine import (DrakeHarmonicRig, SweepSettings, check_frequencies,
                                             stepped_sine_sweep)
from qzs_drake.diagrams.simulation import make_simulator
from qzs_drake.params.model_file import load_model
from qzs_drake.systems.base_excitation import SineBaseExcitation


def exact_base_transmissibility(r, zeta):
    """Linear base excitation, mass over base (acceleration, or displacement):
    H = (1 + 2 i zeta r) / (1 - r^2 + 2 i zeta r) -- |H| is the textbook
    sqrt((1 + (2 zeta r)^2) / ((1 - r^2)^2 + (2 zeta r)^2))."""
    return (1 + 2j * zeta * r) / (1 - r * r + 2j * zeta * r)


def db(x):
    return 20 * math.log10(x)


# ------------------------------------------------------------- analytic rigs
class AnalyticRig:
    """A HarmonicRig without Drake: output = gain(f) * input, plus a transient that
    decays with time constant ``tau_s`` from every frequency change, plus optional
    extra lines (f/2, or an incommensurate one)."""

    input_name, output_name = "u", "y"

    def __init__(self, gain=0.5, tau_s=0.0, subharmonic=0.0, incommensurate=0.0):
        self.gain, self.tau, self.sub, self.inc = gain, tau_s, subharmonic, incommensurate
        self.t = None
        self.calls = []  # (time of set_excitation, f, amplitude, phase-zero time)

    def initialize(self):
        self.t = 0.0

    def time_s(self):
        return self.t

    def set_excitation(self, frequency_hz, amplitude, phase_zero_time_s):
        self.calls.append((self.t, frequency_hz, amplitude, phase_zero_time_s))
        self.f, self.A, self.t0 = frequency_hz, amplitude, phase_zero_time_s

    def advance_to(self, t_s):
        assert t_s >= self.t - 1e-12
        self.t = t_s

    def signals(self, t):
        w = 2 * math.pi * self.f
        tau = t - self.t0
        u = self.A * np.sin(w * tau)
        y = self.gain * u + 0.3 * self.A * self.sub * np.sin(0.5 * w * tau + 0.4) \
            + 0.2 * self.A * self.inc * np.sin(w * math.sqrt(2) * 0.37 * tau)
        if self.tau:
            y = y + self.A * np.exp(-tau / self.tau) * np.cos(2 * math.pi * 3.3 * tau)
        return u, y

    def sample(self, times_s):
        assert abs(times_s[0] - self.t) < 1e-9 and np.all(np.diff(times_s) > 0)
        self.t = float(times_s[-1])
        return self.signals(np.asarray(times_s))


def test_sweep_orders_frequencies_and_continues_in_time():
    rig = AnalyticRig(gain=0.5)
    seen = []
    res = stepped_sine_sweep(rig, [9.0, 3.0, 5.0], 2.0, "both", SweepSettings(settle_periods=4, record_periods=6),
                             progress=lambda done, total, p: seen.append((done, total, p.frequency_hz)))
    assert [(p.direction, p.frequency_hz) for p in res.points] == \
        [("up", 3.0), ("up", 5.0), ("up", 9.0), ("down", 9.0), ("down", 5.0), ("down", 3.0)]
    assert seen == [(i + 1, 6, p.frequency_hz) for i, p in enumerate(res.points)]
    # each frequency starts where the previous one ended, at phase zero, after whole periods
    t = 0.0
    for (t_set, f, amp, t_zero), p in zip(rig.calls, res.points):
        assert t_set == pytest.approx(t) and t_zero == pytest.approx(t) and amp == 2.0
        t += p.periods_simulated / f
    assert res.simulated_time_s == pytest.approx(t)
    for p in res.points:
        tr = p.transmissibility
        assert tr.first_harmonic_db == pytest.approx(db(0.5), abs=1e-9)
        assert tr.rms_db == pytest.approx(db(0.5), abs=1e-9)
        assert tr.peak_to_peak_db == pytest.approx(db(0.5), abs=1e-6)
        assert p.periodic_at_forcing_period and p.periods_simulated == 10
        assert [c.label for c in p.components.components] == ["f"]
        assert p.as_dict()["transmissibility_db"]["first_harmonic"] == tr.first_harmonic_db


def test_sweep_settles_longer_until_the_transient_has_died():
    tau = 0.4  # s; at 10 Hz the transient needs about tau * ln(1/1e-3) = 2.8 s = 28 periods
    rig = AnalyticRig(gain=0.5, tau_s=tau)
    res = stepped_sine_sweep(rig, [10.0], 1.0, settings=SweepSettings(settle_periods=4, record_periods=6))
    p = res.points[0]
    assert p.steady.steady and p.periodic_at_forcing_period
    assert p.periods_simulated > 28  # it had to back off at least once
    # what is left of the transient over the analysed part is below the tolerance
    assert p.transmissibility.first_harmonic_db == pytest.approx(db(0.5), abs=0.02)
    # and with a budget too small to wait, the point is reported as not steady
    rig = AnalyticRig(gain=0.5, tau_s=tau)
    p = stepped_sine_sweep(rig, [10.0], 1.0, settings=SweepSettings(settle_periods=4, record_periods=6,
                                                                    max_periods=10)).points[0]
    assert p.periods_simulated == 10 and not p.steady.steady and not p.periodic_at_forcing_period


def test_sweep_reports_a_period_doubled_response_as_not_periodic_at_f():
    rig = AnalyticRig(gain=0.5, subharmonic=1.0)
    p = stepped_sine_sweep(rig, [8.0], 1.0, settings=SweepSettings(settle_periods=2, record_periods=12)).points[0]
    assert p.steady.steady and p.steady.period_multiple == 2
    assert not p.periodic_at_forcing_period
    sub = p.components.of_kind("subharmonic")
    assert [c.label for c in sub] == ["f/2"] and sub[0].amplitude == pytest.approx(0.3, rel=1e-6)
    row = p.as_dict()
    assert row["period_multiple"] == 2 and row["periodic_at_forcing_period"] is False


def test_sweep_reports_quasi_periodic_content_as_not_steady():
    rig = AnalyticRig(gain=0.5, incommensurate=1.0)
    p = stepped_sine_sweep(rig, [8.0], 1.0, settings=SweepSettings(settle_periods=2, record_periods=12,
                                                                   max_periods=40)).points[0]
    assert not p.steady.steady and not p.periodic_at_forcing_period
    assert p.periods_simulated <= 40
    assert p.components.of_kind("other")


def test_sweep_amplitude_may_depend_on_frequency():
    rig = AnalyticRig()
    res = stepped_sine_sweep(rig, [2.0, 4.0], lambda f: 1.0 / f ** 2)
    assert [c[2] for c in rig.calls] == [0.25, 1.0 / 16]
    assert res.points[1].input_first_harmonic == pytest.approx(1.0 / 16, rel=1e-9)


@pytest.mark.parametrize("freqs, match", [([4.0, 0.0], r"frequencies_hz\[1\]"), ([-2.0], r"frequencies_hz\[0\]"),
                                          ([float("nan")], "frequencies_hz"), ([], "at least one"),
                                          ("abc", "frequencies_hz")])
def test_sweep_refuses_bad_frequencies_naming_the_parameter(freqs, match):
    with pytest.raises(ValueError, match=match):
        stepped_sine_sweep(AnalyticRig(), freqs, 1.0)


def test_sweep_refuses_bad_direction_amplitude_and_settings():
    with pytest.raises(ValueError, match="direction"):
        stepped_sine_sweep(AnalyticRig(), [1.0], 1.0, direction="sideways")
    for bad in (float("nan"), 0.0, -1.0, lambda f: 1.0 if f < 2 else 0.0):
        rig = AnalyticRig()
        with pytest.raises(ValueError, match="amplitude"):
            stepped_sine_sweep(rig, [1.0, 3.0], bad)
        assert rig.calls == []  # refused before anything ran
    with pytest.raises(ValueError, match="samples_per_period"):
        SweepSettings(samples_per_period=4)
    with pytest.raises(ValueError, match="max_periods"):
        SweepSettings(settle_periods=10, record_periods=12, max_periods=15)
    with pytest.raises(ValueError, match="min_steady_periods"):
        SweepSettings(record_periods=6, min_steady_periods=7)
    assert check_frequencies((1, 2.5)) == [1.0, 2.5]


# -------------------------------------------------------- a linear Drake rig
class LinearIsolator(LeafSystem):
    """m x'' = k (x_b - x) + c (v_b - v); output the mass acceleration (test-only model)."""

    def __init__(self, k, c, m):
        super().__init__()
        self.k, self.c, self.m = k, c, m
        self.DeclareContinuousState(1, 1, 0)
        self.base = self.DeclareVectorInputPort("base_motion", 3)
        self.DeclareVectorOutputPort("mass_acceleration", 1, self._out)

    def _acc(self, context):
        x, v = context.get_continuous_state_vector().CopyToVector()
        xb, vb, _ = self.base.Eval(context)
        return (self.k * (xb - x) + self.c * (vb - v)) / self.m

    def _out(self, context, output):
        output.SetAtIndex(0, self._acc(context))

    def DoCalcTimeDerivatives(self, context, derivatives):
        v = context.get_continuous_state_vector().GetAtIndex(1)
        derivatives.get_mutable_vector().SetFromVector([v, self._acc(context)])


def linear_rig(k, c, m):
    builder = DiagramBuilder()
    source = builder.AddNamedSystem("source", SineBaseExcitation(0.0, 1.0))
    plant = builder.AddNamedSystem("isolator", LinearIsolator(k, c, m))
    builder.Connect(source.GetOutputPort("base_motion"), plant.get_input_port(0))
    simulator = make_simulator(builder.Build(), accuracy=1e-8)

    def set_excitation(context, f, amplitude, t0):
        source.set_sine(context, amplitude_m=amplitude, frequency_hz=f,
                        phase_rad=math.fmod(-2 * math.pi * f * t0, 2 * math.pi))

    return DrakeHarmonicRig(simulator, set_excitation, source.GetOutputPort("base_motion"),
                            plant.GetOutputPort("mass_acceleration"), input_index=2)


def test_linear_drake_rig_matches_the_exact_base_excitation_transmissibility():
    k, m, zeta = 1.0e4, 1.0, 0.1
    c = 2 * zeta * math.sqrt(k * m)
    fn = math.sqrt(k / m) / (2 * math.pi)
    freqs = [0.3 * fn, 0.8 * fn, fn, 1.3 * fn, 3.0 * fn]
    res = stepped_sine_sweep(linear_rig(k, c, m), freqs, 1e-3, "up", SweepSettings(settle_periods=12))
    for p in res.points:
        H = exact_base_transmissibility(p.frequency_hz / fn, zeta)
        tr = p.transmissibility
        for value in (tr.first_harmonic_db, tr.peak_to_peak_db, tr.rms_db):  # linear: all three are |H|
            assert value == pytest.approx(db(abs(H)), abs=0.005), p.frequency_hz
        assert tr.phase_deg == pytest.approx(math.degrees(cmath.phase(H)), abs=0.05)
        assert p.periodic_at_forcing_period
        assert [c.label for c in p.components.components] == ["f"]


# --------------------------------------------------------------- disk stack
def seed_params(mass_kg, c_n_s_per_mm):
    return load_model("seed-000", mass_kg=mass_kg, c_n_s_per_m=c_n_s_per_mm * 1e3)


def test_disk_stack_small_amplitude_matches_its_linearisation():
    params = seed_params(10.7, 0.05)
    state = params.stack.stable_equilibria_for_load(params.mass_kg * params.gravity_m_s2)[0]
    k, m, c = state.stack_stiffness_n_per_m, params.mass_kg, params.element("damper").p["c_n_s_per_m"]
    fn = math.sqrt(k / m) / (2 * math.pi)
    zeta = c / (2 * math.sqrt(k * m))
    freqs = [0.5 * fn, 0.9 * fn, 1.2 * fn, 2.0 * fn]
    res = stepped_sine_sweep(harmonic_rig(params), freqs, 1e-7, "up",
                             SweepSettings(settle_periods=40, record_periods=8))
    for p in res.points:
        H = exact_base_transmissibility(p.frequency_hz / fn, zeta)
        assert p.transmissibility.first_harmonic_db == pytest.approx(db(abs(H)), abs=0.01), p.frequency_hz
        assert p.transmissibility.phase_deg == pytest.approx(math.degrees(cmath.phase(H)), abs=0.2)


def test_seed_000_sweep_reproduces_the_digest_values():
    # digest: a plain scipy stepped-sine of 11.2 kg, c 0.2 N s/mm, 0.5 mm pk-pk gives
    # first-harmonic transmissibility +3.4 dB at 4 Hz falling to -19.0 dB at 26 Hz
    res = stepped_sine_sweep(harmonic_rig(seed_params(11.2, 0.2)), [4.0, 26.0], 0.25e-3)
    got = [p.transmissibility.first_harmonic_db for p in res.points]
    assert got[0] == pytest.approx(3.4, abs=0.05)
    assert got[1] == pytest.approx(-19.0, abs=0.05)
    assert all(p.periodic_at_forcing_period for p in res.points)
    assert res.points[0].components.of_kind("harmonic")[1].label == "2f"  # super-harmonics present


def test_nonlinear_resonance_jumps_up_and_down_sweeps_differ_only_at_large_amplitude():
    # 10.7 kg sits before flat, where the stack softens: the resonance bends to lower
    # frequency, so a down sweep stays on the upper branch longer than an up sweep.
    params = seed_params(10.7, 0.05)
    freqs = [5.5, 6.0, 6.5, 7.0, 7.5]
    settings = SweepSettings(settle_periods=24, record_periods=8)

    def both(amplitude_m):
        res = stepped_sine_sweep(harmonic_rig(params), freqs, amplitude_m, "both", settings)
        up = {p.frequency_hz: p.transmissibility.first_harmonic_db for p in res.direction("up")}
        down = {p.frequency_hz: p.transmissibility.first_harmonic_db for p in res.direction("down")}
        return np.array([down[f] - up[f] for f in freqs])

    large = both(0.05e-3)  # seed 000's forced case: x_b = 0.05 sin(2 pi f t) mm
    assert np.max(large) > 2.0  # the down sweep is on the resonant branch where the up one is not
    assert int(np.argmax(large)) in (1, 2, 3)  # near the resonance, not at the ends
    assert abs(large[0]) < 0.05 and abs(large[-1]) < 0.05
    small = both(0.002e-3)
    assert np.max(np.abs(small)) < 0.05
