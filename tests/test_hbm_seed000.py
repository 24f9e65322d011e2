"""Seed 000 by harmonic balance, checked against the Drake time domain.

Case of issue 9: m 10.7 kg, c 0.2 N s/mm, base 0.5 mm pk-pk.  The period-1 response loses
stability by period doubling near 9 Hz and regains it near 16.5 Hz; in between the response is
period-2 (the f/2 line the stepped sine shows at 12 and 14 Hz).  Every HB claim here is checked
against Drake's own simulation (the plant the stepped sine uses), none against numbers this code
produced."""

import numpy as np
import pytest

from qzs_drake.analyses.rig_harmonic import harmonic_rig
from qzs_drake.analyses.hbm.branches import frequency_response
from qzs_drake.analyses.hbm.crosscheck import crosscheck
from qzs_drake.analyses.hbm.models import hb_model
from qzs_drake.analyses.hbm.rows import sweep_rows
from qzs_drake.analyses.hbm.sweep import hbm_sweep_rows
from qzs_drake.analyses.stepped_sine import stepped_sine_sweep
from qzs_drake.elements.disk_stack import DiskStackElement
from qzs_drake.params.model_file import load_model
from qzs_drake.physics.coned_disk import ConedDisk
from qzs_drake.physics.disk_stack import DiskStack

AMPLITUDE_M = 0.25e-3
DB = 0.05


@pytest.fixture(scope="module")
def case():
    params = load_model("seed-000", mass_kg=10.7, c_n_s_per_m=200.0)
    return params, frequency_response(hb_model(params), AMPLITUDE_M, 4.0, 26.0)


def test_period_doubling_points_located_and_confirmed_in_the_time_domain(case):
    """Two period doublings on the period-1 branch (located within 1e-3 Hz by bisection); just
    outside the unstable interval Drake started on the period-1 orbit stays on it (the deviation
    decays), just inside it leaves it (grows); the growth per period is the largest multiplier."""
    params, fr = case
    pd = sorted(b.frequency_hz for b in fr.bifurcations if b.kind == "period_doubling" and b.branch_id == 0)
    assert len(pd) == 2
    assert 8.0 < pd[0] < 10.0 and 15.5 < pd[1] < 17.5  # where the stepped sine shows f/2 (notes, issue)
    assert all(b.bracket_hz < 1e-3 for b in fr.bifurcations)
    main = fr.branches[0]
    rig = harmonic_rig(params, accuracy=1e-9, max_step_s=2e-3)
    for f, unstable in ((pd[0] - 0.3, False), (pd[0] + 0.3, True), (pd[1] - 0.3, True), (pd[1] + 0.3, False)):
        (y, lam, _), = main.solutions_at(f)
        r = crosscheck(params, main.hb, y, lam, periods=14, perturbation=1e-3, rig=rig)
        assert r["stable"] is (not unstable)
        assert r["growth_per_period"] is not None
        assert (r["growth_per_period"] > 1.0) is unstable, (f, r["growth_per_period"])
        assert abs(r["growth_per_period"] - r["largest_multiplier"]) < 0.01, (f, r["growth_per_period"],
                                                                               r["largest_multiplier"])


def test_period_two_answers_at_12_and_14_hz_match_the_stepped_sine(case):
    """The HB sweep answers at 12 and 14 Hz are the period-2 branch's and agree with Drake's stepped
    sine (its own settling from rest, 16 samples per period) within 0.05 dB, all three definitions;
    the unstable period-1 orbit there is 0.5 dB or more off (a plain HB would be confidently wrong)."""
    params, fr = case
    rows = sweep_rows(fr, [12.0, 14.0], "up")
    td = stepped_sine_sweep(harmonic_rig(params), [12.0, 14.0], AMPLITUDE_M, "up").as_dicts()
    for r, t in zip(rows, td):
        assert r["branch_kind"] == "period-2" and r["stability"] == "stable"
        assert t["period_multiple"] == 2 and r["period_multiple"] == 2
        assert {c["label"] for c in r["components"]} >= {"f/2", "f", "3f/2"}
        for k in ("first_harmonic", "peak_to_peak", "rms"):
            assert abs(r["transmissibility_db"][k] - t["transmissibility_db"][k]) < DB, (r["frequency_hz"], k)
        (y, lam, _), = fr.branches[0].solutions_at(r["frequency_hz"])
        from qzs_drake.analyses.hbm.rows import transmissibility

        p1 = transmissibility(fr.branches[0].hb, y, lam)
        assert abs(p1["first_harmonic"] - t["transmissibility_db"]["first_harmonic"]) > 0.5


def test_stable_orbits_started_in_drake_stay_periodic_and_match(case):
    """Drake started on a stable HB orbit stays on it: the deviation never grows, and the last
    period's transmissibility equals HB's within 0.05 dB (period-1 at 6 and 22 Hz, period-2 at 13 Hz)."""
    params, fr = case
    rig = harmonic_rig(params, accuracy=1e-9, max_step_s=2e-3)
    for br_id, f in ((0, 6.0), (1, 13.0), (0, 22.0)):
        br = fr.branches[br_id]
        (y, lam, _), = br.solutions_at(f)
        r = crosscheck(params, br.hb, y, lam, periods=6, rig=rig)
        assert r["stable"]
        assert np.max(r["deviation"]) < 1e-3
        assert max(abs(v) for v in r["difference_db"].values()) < DB


def test_warnings_for_rows_outside_the_valid_range():
    """The same range checks as the stepped sine (``analyses.validity``): at 11.2 kg the stack works
    around flat (its QZS point, inside the usable stroke of flat plus one cone height), so neither
    method warns; past the stroke both say so; at 10.7 kg and 22 Hz the orbit stays inside."""
    p112 = load_model("seed-000", mass_kg=11.2, c_n_s_per_m=200.0)
    rows = hbm_sweep_rows(p112, [4.0, 26.0], AMPLITUDE_M, "up")
    td = stepped_sine_sweep(harmonic_rig(p112), [4.0, 26.0], AMPLITUDE_M, "up").as_dicts()
    assert [r["warnings"] for r in rows] == [r["warnings"] for r in td] == [[], []]
    model = hb_model(p112)
    stroke_m = sum(d.cone_height_m for d in p112.stack.disks) + max(d.cone_height_m for d in p112.stack.disks)

    def orbit_warnings(D):  # the model's own check of an orbit of stack compressions D (base at rest)
        D = np.asarray(D, dtype=float)
        return model.check_orbit((-D)[:, None], np.zeros((D.size, 1)), np.zeros(D.size), np.zeros(D.size)).warnings

    assert any("far past flat" in w for w in orbit_warnings([1.0e-3, stroke_m + 1e-4]))
    assert orbit_warnings([1.0e-3, stroke_m - 1e-4]) == []
    p107 = load_model("seed-000", mass_kg=10.7, c_n_s_per_m=200.0)
    (row,) = hbm_sweep_rows(p107, [22.0], AMPLITUDE_M, "up")
    assert row["warnings"] == [] and row["converged_in_h"]


def test_non_identical_stack_matches_the_stepped_sine():
    """Two different disks (the node solved per sample, Newton along the branch): HB sweep rows equal
    Drake's stepped sine within 0.05 dB."""
    stack = DiskStack([ConedDisk.from_mm(34.5, 22.4, 0.5, 0.6, 200, force_form="seed"),
                       ConedDisk.from_mm(34.5, 22.4, 0.55, 0.55, 200, force_form="seed")])
    params = _with_stack(stack)
    freqs = [5.0, 9.0, 15.0]
    rows = hbm_sweep_rows(params, freqs, AMPLITUDE_M, "up")
    td = stepped_sine_sweep(harmonic_rig(params), freqs, AMPLITUDE_M, "up").as_dicts()
    for r, t in zip(rows, td):
        for k in ("first_harmonic", "peak_to_peak", "rms"):
            assert abs(r["transmissibility_db"][k] - t["transmissibility_db"][k]) < DB, (r["frequency_hz"], k)


def _with_stack(stack, mass_kg=8.0):
    """Seed 000's rig (c 0.2 N s/mm) on another stack."""
    base = load_model("seed-000", mass_kg=mass_kg, c_n_s_per_m=200.0)
    return base.with_element(DiskStackElement.from_stack("stack", ("mass", "base"), stack)).with_(
        name="two different disks")


def _two_disk_params(top_cone_height_mm=0.6):
    return _with_stack(DiskStack([ConedDisk.from_mm(34.5, 22.4, 0.5, top_cone_height_mm, 200, force_form="seed"),
                                  ConedDisk.from_mm(34.5, 22.4, 0.55, 0.55, 200, force_form="seed")]))


@pytest.mark.parametrize("top_cone_height_mm,freqs,what", [(0.4, [13.0, 14.0], "meets its seat"),
                                                          (0.6, [9.0, 15.0], "lifts off")])
def test_rows_on_a_seat_or_lifting_off_are_flagged_and_answered_in_the_time_domain(top_cone_height_mm, freqs, what):
    """A top disk of cone height 0.4 mm (its seat at 0.8 mm, one cone height past flat), 14 Hz: the
    orbit presses it onto its seat; 0.6 mm, 15 Hz: the orbit lifts off (compression below 0).  Those
    rows are flagged (not converged in H, a warning naming the seat / the lift-off) and answered by the
    Drake stepped sine, equal to Drake's own sweep within 0.05 dB; the first row's orbit stays inside
    [0, stops] and is pure harmonic balance."""
    params = _two_disk_params(top_cone_height_mm)
    rows = hbm_sweep_rows(params, freqs, AMPLITUDE_M, "up")
    td = stepped_sine_sweep(harmonic_rig(params), freqs, AMPLITUDE_M, "up").as_dicts()
    inside, hit = rows
    assert inside["method"] == "hbm" and inside["fallback"] is None and inside["converged_in_h"]
    assert not any("seat" in w or "lifts off" in w for w in inside["warnings"])
    assert hit["method"] == "stepped_sine" and hit["fallback"] == "time_domain"
    assert hit["converged_in_h"] is False
    assert any(what in w and "time-domain fallback" in w for w in hit["warnings"]), hit["warnings"]
    for r, t in zip(rows, td):
        for k in ("first_harmonic", "peak_to_peak", "rms"):
            assert abs(r["transmissibility_db"][k] - t["transmissibility_db"][k]) < DB, (r["frequency_hz"], k)
