"""physics_checks.friction_signature: dry friction's equivalent damping 4 F_c / (pi w |Z|) falls with
the motion's amplitude; the check vetoes friction only on evidence against it."""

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
