"""physics_checks.friction_signature: dry friction's equivalent damping 4 F_c / (pi w |Z|) falls with
the motion's amplitude; the check vetoes friction only on evidence against it."""

import pytest

from qzs_drake.analyses.calibration.physics_checks import friction_signature


def _law(fr, vi):
    return {"friction": {"r2": fr}, "viscous": {"r2": vi}}


def test_a_constant_damping_error_vetoes_friction():
    ok, note = friction_signature(_law(0.10, 0.90), n_runs=6, amplitude_spread=3.0)
    assert not ok and "does not fall with amplitude" in note


def test_a_falling_damping_error_passes():
    ok, note = friction_signature(_law(0.95, 0.20), n_runs=6, amplitude_spread=3.0)
    assert ok and "falls with amplitude" in note


def test_no_evidence_either_way_is_not_a_veto():
    # the real QZS linkage isolator: R^2 0.03 for friction against 0.12 for a constant
    ok, note = friction_signature(_law(0.03, 0.12), n_runs=11, amplitude_spread=2.0)
    assert ok and "inconclusive" in note


def test_too_few_runs_is_not_tested():
    ok, note = friction_signature(_law(0.0, 0.99), n_runs=2, amplitude_spread=3.0)
    assert ok and "not tested" in note


# ------------------------------------------------ a mass error moves the resonance
import math  # noqa: E402

from qzs_drake.analyses.calibration.physics_checks import resonance_signature  # noqa: E402

FREQS_HZ = (4.0, 6.0, 9.0, 13.0, 18.0)


def _rows(m_analysed, m_true, k_true, c_true, m_model, k_model, c_model):
    """describing_functions rows of a linear oscillator under base excitation, closed form:
    m_true a = k_true z + c_true dz/dt, so A_1 / Z_1 = (k_true + i w c_true) / m_true; the
    'measured' restoring force is m_analysed a (the mass the analysis assumes), the model's
    is k_model z + c_model dz/dt."""
    rows = []
    for f in FREQS_HZ:
        w = 2 * math.pi * f
        H = m_analysed * (k_true + 1j * w * c_true) / m_true
        rows.append({"frequency_hz": f, "k_eq_measured_n_per_m": H.real, "c_eq_measured_n_s_per_m": H.imag / w,
                     "k_eq_model_n_per_m": k_model, "c_eq_model_n_s_per_m": c_model})
    return rows


def test_a_mass_that_moves_the_resonance_back_passes():
    # a stiffening spring: the true 11.5 kg sits where k = 18 kN/m, the declared 11 kg where k = 16 kN/m
    before = _rows(11.0, 11.5, 18e3, 150.0, 11.0, 16e3, 150.0)
    after = _rows(11.5, 11.5, 18e3, 150.0, 11.5, 18e3, 150.0)
    ok, note, stats = resonance_signature(before, after, 11.0, 11.5)
    assert ok, note
    # the declared model's apparent natural frequency against the data's, closed form
    assert stats["frequency_error_rms_before_hz"] == pytest.approx(
        math.sqrt(18e3 / 11.5) / (2 * math.pi) - math.sqrt(16e3 / 11.0) / (2 * math.pi), rel=1e-9)
    assert stats["frequency_error_rms_after_hz"] == pytest.approx(0.0, abs=1e-9)


def test_a_damping_error_is_not_a_mass_error():
    before = _rows(11.0, 11.0, 16e3, 600.0, 11.0, 16e3, 150.0)  # c is wrong, the resonance is where it was
    after = _rows(11.2, 11.0, 16e3, 600.0, 11.2, 16.2e3, 150.0)
    ok, note, _ = resonance_signature(before, after, 11.0, 11.2)
    assert not ok and "out of phase" in note


def test_a_mass_that_leaves_the_resonance_where_it_was_fails():
    before = _rows(11.0, 11.5, 18e3, 150.0, 11.0, 16e3, 150.0)
    after = _rows(11.1, 11.5, 18e3, 150.0, 11.1, 16.1e3, 150.0)
    ok, note, _ = resonance_signature(before, after, 11.0, 11.1)
    assert not ok and "does not move the resonance" in note


def test_an_error_of_both_signs_is_not_one_mass():
    before = _rows(11.0, 11.5, 18e3, 150.0, 11.0, 16e3, 150.0)
    for r in before[:2]:  # the model too stiff in two runs, too soft in three
        r["k_eq_model_n_per_m"] = r["k_eq_measured_n_per_m"] + 3e3
    after = _rows(11.5, 11.5, 18e3, 150.0, 11.5, 18e3, 150.0)
    ok, note, _ = resonance_signature(before, after, 11.0, 11.5)
    assert not ok and "of one sign" in note
