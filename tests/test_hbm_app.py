"""``python -m qzs_drake.frf``: rows in the sweep's schema, bifurcations, plot, exit codes."""

import json

import pytest

from qzs_drake.apps.frf import main
from qzs_drake.errors import EXIT_INPUT

SWEEP_KEYS = {"frequency_hz", "direction", "transmissibility_db", "phase_deg", "periodic_at_forcing_period",
              "steady", "period_multiple", "steady_tolerance", "periods_simulated", "periods_analysed",
              "amplitude", "input_first_harmonic", "output_first_harmonic", "components"}


def test_frf_writes_rows_bifurcations_and_a_plot(tmp_path, capsys):
    out, png = tmp_path / "frf.json", tmp_path / "frf.png"
    assert main(["seed-000", "--mass-kg", "10.7", "--c-n-s-per-mm", "0.2", "--amplitude-mm-pk-pk", "0.5",
                 "--freqs-hz", "6,12,20", "--json", str(out), "--plot", str(png), "--quiet"]) == 0
    doc = json.loads(out.read_text())
    assert doc["format"] == "qzs-frf/1"
    rows = doc["rows"]
    assert all(SWEEP_KEYS <= set(r) for r in rows)
    assert all({"stability", "branch_id", "largest_multiplier", "warnings"} <= set(r) for r in rows)
    at12 = [r for r in rows if r["frequency_hz"] == 12.0]
    assert {r["branch_kind"] for r in at12} == {"period-1", "period-2"}  # both, with their stability
    assert {r["stability"] for r in at12} == {"stable", "unstable"}
    assert [b["kind"] for b in doc["bifurcations"]].count("period_doubling") == 2
    assert png.stat().st_size > 10_000


def test_frf_sweep_direction_gives_the_stable_answer(tmp_path):
    out = tmp_path / "up.json"
    assert main(["dmax", "--amplitude-mm", "5", "--freqs-hz", "0.5,1,2", "--direction", "up", "--json", str(out),
                 "--quiet"]) == 0
    rows = json.loads(out.read_text())["rows"]
    assert [r["direction"] for r in rows] == ["up"] * 3 and all(r["stability"] == "stable" for r in rows)


@pytest.mark.parametrize("argv, culprit", [
    (["no-such-model"], "no-such-model"),
    (["seed-000", "--freqs-hz", "4:2:1"], "--freqs-hz"),
    (["seed-000", "--mass-kg", "-1"], "--mass-kg"),
    (["seed-000", "--json", "/no/such/dir/out.json"], "--json"),
])
def test_bad_input_exits_2_naming_the_culprit(argv, culprit, capsys):
    assert main(argv) == EXIT_INPUT  # the shared runner: exit status returned, no traceback
    err = capsys.readouterr().err
    assert culprit in err and "Traceback" not in err
