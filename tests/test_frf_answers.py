"""``frf`` answers every requested frequency, or marks it unanswered with the reason, and its exit
status says which (issue 18 item 7): a branch that stops short, a mass the stack cannot carry, a
range whose start harmonic balance cannot solve from rest, an amplitude it cannot start at all."""

import json

import pytest

from qzs_drake.apps.frf import main
from qzs_drake.errors import EXIT_COMPUTATION, EXIT_INPUT, EXIT_OK
from qzs_drake.params.model_file import load_model
from qzs_drake.apps.sweep import parse_frequencies


def _answered(doc) -> set:
    return {r["frequency_hz"] for r in doc["rows"]}


@pytest.fixture
def branch_stops_at_6p5_hz(monkeypatch):
    """The period-1 continuation stops at 6.5 Hz ("step length below ds_min", as dmax's did at 100 mm
    near 1.3 Hz before issue 19's linkage), and no solution is found from the top of the range down:
    a branch that stops short, made on purpose so the test does not depend on where a model's does."""
    from qzs_drake.analyses.hbm import branches
    from qzs_drake.analyses.hbm.harmonic_balance import NewtonFailure

    real = branches.continue_curve

    def short(hb, y0, lam0, lam_min, lam_max, direction=1.0, *args, **kwargs):
        if direction < 0:
            raise NewtonFailure("no period-1 solution from rest at the top of the range")
        curve = real(hb, y0, lam0, lam_min, lam_max, direction, *args, **kwargs)
        if hb.subharmonic == 1:
            keep = [i for i, lam in enumerate(curve.lam) if hb.frequency_hz(lam) <= 6.5]
            for name in ("y", "lam", "tangent", "iterations", "data"):
                values = getattr(curve, name)
                setattr(curve, name, [values[i] for i in keep if i < len(values)])
            curve.stopped = "step length below ds_min"
        return curve

    monkeypatch.setattr(branches, "continue_curve", short)


def test_a_branch_that_stops_short_marks_the_rest_unanswered(branch_stops_at_6p5_hz, tmp_path, capsys):
    """Before: exit 0 with the rows up to the stop and no word (dmax at 100 mm, 0.5:5:0.5 Hz: 2 rows
    of 10); now every frequency is a row or unanswered with the reason, the document says complete:
    false, and the exit status is 3."""
    out = tmp_path / "frf.json"
    freqs = parse_frequencies("4:10:1")
    assert main(["seed-000", "--freqs-hz", "4:10:1", "--json", str(out), "-q"]) == EXIT_COMPUTATION
    err = capsys.readouterr().err
    doc = json.loads(out.read_text())
    unanswered = {u["frequency_hz"]: u["reason"] for u in doc["unanswered"]}
    assert doc["complete"] is False and set(unanswered) == {7.0, 8.0, 9.0, 10.0}
    assert _answered(doc) | set(unanswered) == set(freqs) and not _answered(doc) & set(unanswered)
    assert all("stopped: step length below ds_min" in why for why in unanswered.values())  # the branch's reason
    assert f"{len(unanswered)} of {len(freqs)} requested frequencies have no answer" in err
    assert "unanswered" in err


def test_a_sweep_direction_answers_every_frequency_where_the_branch_stops(branch_stops_at_6p5_hz, tmp_path):
    """The same branch swept up: what harmonic balance cannot reach comes from the stepped sine (as
    ``sweep --method hbm`` does), each such row saying why."""
    out = tmp_path / "up.json"
    freqs = parse_frequencies("5,6,8,10")
    assert main(["seed-000", "--freqs-hz", "5,6,8,10", "--direction", "up", "--json", str(out), "-q"]) == EXIT_OK
    doc = json.loads(out.read_text())
    assert doc["complete"] is True and doc["unanswered"] == []
    assert [r["frequency_hz"] for r in doc["rows"]] == freqs
    assert [r["method"] for r in doc["rows"]] == ["hbm", "hbm", "stepped_sine", "stepped_sine"]
    late = doc["rows"][2:]
    assert all(r["fallback"] == "time_domain" for r in late)
    assert all(any("no harmonic-balance branch reaches" in w for w in r["warnings"]) for r in late)


@pytest.mark.parametrize("mass", ["12.6", "1000"])
def test_a_mass_the_stack_cannot_carry_names_the_flag(mass, capsys):
    assert main(["seed-000", "--mass-kg", mass, "--freqs-hz", "6,8"]) == EXIT_INPUT
    err = capsys.readouterr().err
    assert f"--mass-kg {mass}" in err and "cannot carry" in err and "internal error" not in err


def test_a_range_starting_near_resonance_is_answered(tmp_path):
    """seed 000 at 10.7 kg, 8-10 Hz: no solution from rest at 7.84 Hz (the start of the range, next
    to the 7.6 Hz resonance); before, exit 3 at any H; now the branch starts lower and is continued
    up into the range, as 4:26:1 (which covers 8-10 Hz) always was."""
    out, wide = tmp_path / "narrow.json", tmp_path / "wide.json"
    assert main(["seed-000", "--mass-kg", "10.7", "--freqs-hz", "8:10:1", "--json", str(out), "-q"]) == EXIT_OK
    assert main(["seed-000", "--mass-kg", "10.7", "--freqs-hz", "4:26:1", "--json", str(wide), "-q"]) == EXIT_OK
    doc, ref = json.loads(out.read_text()), json.loads(wide.read_text())
    assert doc["complete"] is True and _answered(doc) == {8.0, 9.0, 10.0}
    for r in doc["rows"]:  # the same periodic solutions as the wide range finds there
        same = [w for w in ref["rows"] if w["frequency_hz"] == r["frequency_hz"]
                and w["branch_kind"] == r["branch_kind"]
                and abs(w["transmissibility_db"]["first_harmonic"] - r["transmissibility_db"]["first_harmonic"]) < 1e-3]
        assert same, r["frequency_hz"]


def test_an_amplitude_harmonic_balance_cannot_start_is_answered_in_the_time_domain(tmp_path):
    """seed 000 at 20 mm pk-pk, swept up: before, exit 3 ("no periodic solution found at 3.876 Hz");
    ``sweep --method hbm`` answered in the time domain, and so does frf now, each row saying so."""
    out = tmp_path / "big.json"
    assert main(["seed-000", "--amplitude-mm-pk-pk", "20", "--direction", "up", "--freqs-hz", "4,10", "--json",
                 str(out), "-q"]) == EXIT_OK
    doc = json.loads(out.read_text())
    assert [r["frequency_hz"] for r in doc["rows"]] == [4.0, 10.0] and doc["complete"] is True
    assert all(r["method"] == "stepped_sine" and r["fallback"] == "time_domain" and r["warnings"]
               for r in doc["rows"])


def test_no_start_at_all_says_so_once_naming_what_was_tried(monkeypatch, tmp_path, capsys):
    """When no periodic solution is found from rest anywhere: every frequency is unanswered, the
    message names the frequencies tried and says "harmonic balance of ..." once (it said it twice)."""
    from qzs_drake.analyses.hbm import branches
    from qzs_drake.analyses.hbm.harmonic_balance import NewtonFailure

    def fail(hb, lam):
        raise NewtonFailure("no convergence in 30 iterations")

    monkeypatch.setattr(branches, "solve_from_rest", fail)
    out = tmp_path / "none.json"
    assert main(["seed-000", "--freqs-hz", "8:10:1", "--json", str(out), "-q"]) == EXIT_COMPUTATION
    err = capsys.readouterr().err
    assert err.count("harmonic balance of seed-000") == 1
    assert "3 of 3 requested frequencies have no answer" in err and "7.838" in err  # the start of the range
    assert not out.exists()  # nothing answered: nothing written


def test_the_library_sweep_answers_a_frequency_no_branch_reaches(branch_stops_at_6p5_hz):
    """``hbm_sweep_rows`` (``sweep --method hbm``, ``compare --method hbm``): a frequency past the end of
    every branch comes from the stepped sine instead of an error ("no branch computed reaches").  The
    branch path is the fallback of the stepped rows (issue 16), so it is asked for here; the stepped
    rows themselves follow the orbit from row to row and are not stopped by the short branch."""
    from qzs_drake.analyses.hbm.sweep import hbm_sweep_rows

    rows = hbm_sweep_rows(load_model("seed-000"), [5.0, 8.0], 0.25e-3, "up", stepped=False)
    assert [r["frequency_hz"] for r in rows] == [5.0, 8.0]
    assert rows[0]["method"] == "hbm" and rows[1]["method"] == "stepped_sine"
    stepped = hbm_sweep_rows(load_model("seed-000"), [5.0, 8.0], 0.25e-3, "up")
    assert [r["method"] for r in stepped] == ["hbm", "hbm"]
    assert stepped[1]["transmissibility_db"]["first_harmonic"] == pytest.approx(
        rows[1]["transmissibility_db"]["first_harmonic"], abs=0.05)  # the stepped sine's answer
