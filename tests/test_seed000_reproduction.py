"""Seed 000 reproduced, computed here (issue 2 point 6).  Published numbers:
k ~ 24.5 N/mm and f_n ~ 7.62 Hz at 10.7 kg; free vibration from delta_st + 0.001 mm has
velocity amplitude 0.047 mm/s and acceleration 2.29 mm/s^2 (tests/test_disk_stack_plant.py);
the forced case c 0.05 N s/mm, x_b = 0.05 sin(2 pi 7 t) mm has super-harmonics of 7 Hz
(Appendix F); QZS (11.2 kg) has a lower resonance and a lower transmissibility above
~5 Hz than non-QZS (10.7 kg) (Fig. 16)."""

import numpy as np
import pytest

from qzs_drake.analyses.harmonics import amplitude_spectrum, identify_components
from qzs_drake.analyses.linearization import linearize_disk_stack
from qzs_drake.analyses.rig_harmonic import harmonic_rig
from qzs_drake.analyses.stepped_sine import SweepSettings, stepped_sine_sweep
from qzs_drake.diagrams.rig import build_rig_diagram
from qzs_drake.diagrams.simulation import make_simulator
from qzs_drake.params.model_file import load_model
from qzs_drake.systems.base_excitation import SineBaseExcitation

FS = 500.0  # Hz: sampling for the spectra (>= 20 x the highest line analysed)


def _simulate(model, amplitude_m, frequency_hz, duration_s, offset_m=0.0, fs=FS):
    built = build_rig_diagram(model, source=SineBaseExcitation(amplitude_m, frequency_hz),
                              log_signals=("body_accelerations",), log_period_s=1.0 / fs)
    sim = make_simulator(built.diagram, accuracy=1e-9)
    ctx = sim.get_mutable_context()
    x_eq = built.set_static_equilibrium(ctx).positions_m[0]
    built.plant.GetMyMutableContextFromRoot(ctx).SetContinuousState([x_eq + offset_m, 0.0])
    sim.AdvanceTo(duration_s)
    t, a = built.log(ctx, "body_accelerations")
    return t, a[0]


def test_free_vibration_spectrum_peak_is_the_linearised_frequency():
    params = load_model("seed-000", c_n_s_per_m=0.0)
    f_lin = linearize_disk_stack(params).modes[0]["frequency_hz"]
    t, a = _simulate(params, 0.0, 1.0, 12.0, offset_m=1e-6)
    spec = amplitude_spectrum(t, a, whole_periods=False, window="hann")
    j = int(np.argmax(spec.amplitude[1:])) + 1
    # log-parabolic interpolation of the Hann-windowed peak
    la, lb, lc = np.log(spec.amplitude[j - 1:j + 2])
    peak = spec.frequency_hz[j] + 0.5 * (la - lc) / (la - 2 * lb + lc) * spec.resolution_hz
    assert peak == pytest.approx(f_lin, rel=0.01)
    assert peak == pytest.approx(7.62, rel=0.01)


def test_forced_case_has_super_harmonics_of_7hz():
    params = load_model("seed-000")  # 10.7 kg, c 0.05 N s/mm, seed form
    t, a = _simulate(params, 0.05e-3, 7.0, 6.0, fs=700.0)
    steady = t > 3.0
    analysis = identify_components(t[steady], a[steady], 7.0, relative_threshold=1e-4)
    orders = {int(c.order) for c in analysis.components
              if c.kind == "harmonic" and c.order.denominator == 1}
    first = max(c.amplitude for c in analysis.components if c.kind == "harmonic" and c.order == 1)
    second = max((c.amplitude for c in analysis.components if c.kind == "harmonic" and c.order == 2), default=0.0)
    assert {2, 3} <= orders  # super-harmonics 14 Hz and 21 Hz are in the spectrum
    assert second / first > 1e-3
    # ... and they come from the nonlinearity: 100 x smaller forcing, far weaker 2f
    t2, a2 = _simulate(params, 0.05e-5, 7.0, 6.0, fs=700.0)
    small = identify_components(t2[t2 > 3.0], a2[t2 > 3.0], 7.0, relative_threshold=1e-6)
    first2 = max(c.amplitude for c in small.components if c.kind == "harmonic" and c.order == 1)
    second2 = max((c.amplitude for c in small.components if c.kind == "harmonic" and c.order == 2), default=0.0)
    assert second2 / first2 < 0.1 * second / first


@pytest.fixture(scope="module")
def operating_region_sweeps():
    """Seed Fig. 16: c 0.05 N s/mm, mu 0, x_b = 0.05 sin(2 pi f t) mm, 10.7 and 11.2 kg."""
    freqs = [2.0, 3.0, 3.5, 4.0, 4.5, 5.0, 6.0, 7.0, 7.5, 8.0, 9.0, 10.0, 12.0, 14.0, 17.0, 20.0]
    out = {}
    for mass in (10.7, 11.2):
        rig = harmonic_rig(load_model("seed-000", mass_kg=mass))
        res = stepped_sine_sweep(rig, freqs, 0.05e-3, direction="up",
                                 settings=SweepSettings(settle_periods=12, record_periods=8),
                                 analyse_components=False)
        out[mass] = {p.frequency_hz: p.transmissibility.peak_to_peak_db for p in res.points}
    return out


def test_qzs_side_has_the_lower_resonance(operating_region_sweeps):
    peak = {m: max(curve, key=curve.get) for m, curve in operating_region_sweeps.items()}
    assert peak[11.2] < peak[10.7]
    assert peak[10.7] == pytest.approx(7.5, abs=0.6)  # near f_n 7.62 Hz


def test_qzs_side_transmits_less_above_5hz(operating_region_sweeps):
    non_qzs, qzs = operating_region_sweeps[10.7], operating_region_sweeps[11.2]
    above = [f for f in qzs if f >= 6.0]
    assert all(qzs[f] < non_qzs[f] for f in above), {f: (qzs[f], non_qzs[f]) for f in above}
