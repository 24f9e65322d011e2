"""``python -m qzs_drake.sweep``: arguments, JSON rows, plot, errors that name the culprit."""

import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

from qzs_drake.apps.sweep import main, parse_frequencies
from qzs_drake.params.loading import resolve_parameter_file


def test_parse_frequencies_ranges_are_inclusive_and_lists_mix():
    assert parse_frequencies("4:26:2") == [float(f) for f in range(4, 27, 2)]
    assert parse_frequencies("4,6,10") == [4.0, 6.0, 10.0]
    assert parse_frequencies("0.5:1.5:0.25, 3") == [0.5, 0.75, 1.0, 1.25, 1.5, 3.0]
    assert parse_frequencies("1:2:0.3") == pytest.approx([1.0, 1.3, 1.6, 1.9])


@pytest.mark.parametrize("text", ["0:10:2", "-1,4", "4,0", "4:2:1", "4:8:0", "abc", "4:8", "4,,6", "nan"])
def test_parse_frequencies_refuses_bad_input_naming_the_option(text):
    with pytest.raises(ValueError, match="--freqs-hz"):
        parse_frequencies(text)


def test_app_writes_json_rows_and_a_png(tmp_path, capsys):
    out, png = tmp_path / "sweep.json", tmp_path / "sweep.png"
    rc = main(["seed-000", "--mass-kg", "11.2", "--c-n-s-per-mm", "0.2", "--amplitude-mm-pk-pk", "0.5",
               "--freqs-hz", "12,26", "--direction", "both", "--json", str(out), "--plot", str(png)])
    assert rc == 0
    doc = json.loads(out.read_text())
    assert doc["format"] == "qzs-sweep/2"
    assert doc["model"]["mass_kg"] == 11.2 and doc["model"]["c_n_s_per_mm"] == pytest.approx(0.2)
    assert doc["excitation"]["amplitude_mm"] == pytest.approx(0.25)
    rows = doc["rows"]
    assert [(r["frequency_hz"], r["direction"]) for r in rows] == [(12.0, "up"), (26.0, "up"), (26.0, "down"),
                                                                    (12.0, "down")]
    for r in rows:
        assert set(r["transmissibility_db"]) == {"first_harmonic", "peak_to_peak", "rms"}
        assert all(math.isfinite(v) for v in r["transmissibility_db"].values())
        assert isinstance(r["periodic_at_forcing_period"], bool)
        assert r["components"][0]["kind"] == "harmonic"
    # the same steady response up and down, well above resonance; the digest's -19.0 dB at 26 Hz
    assert rows[1]["transmissibility_db"]["first_harmonic"] == pytest.approx(-19.0, abs=0.05)
    assert rows[1]["transmissibility_db"]["rms"] == pytest.approx(rows[2]["transmissibility_db"]["rms"], abs=1e-3)
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    table = capsys.readouterr().out.strip().split("\n")
    assert "T1 dB" in table[0] and len(table) == 5 and table[2].split()[:2] == ["26.000", "up"]


def test_app_reads_any_parameter_file_of_the_schema(tmp_path):
    data = json.loads(Path(resolve_parameter_file("seed-000", "qzs-disk-stack/1")).read_text())
    data["name"] = "heavier-damped"
    data["damping"] = {"model": "viscous", "c_n_s_per_mm": 0.5}
    path = tmp_path / "mine.json"
    path.write_text(json.dumps(data))
    out = tmp_path / "o.json"
    assert main([str(path), "--mass-kg", "11.2", "--freqs-hz", "20", "--json", str(out), "--quiet"]) == 0
    doc = json.loads(out.read_text())
    assert doc["model"]["name"] == "heavier-damped" and doc["model"]["c_n_s_per_mm"] == pytest.approx(0.5)
    # more damping passes more at 20 Hz (above resonance) than c = 0.2
    out2 = tmp_path / "o2.json"
    main(["seed-000", "--mass-kg", "11.2", "--c-n-s-per-mm", "0.2", "--freqs-hz", "20", "--json", str(out2), "--quiet"])
    t_05 = doc["rows"][0]["transmissibility_db"]["first_harmonic"]
    t_02 = json.loads(out2.read_text())["rows"][0]["transmissibility_db"]["first_harmonic"]
    assert t_05 > t_02 + 1.0


@pytest.mark.parametrize("args, match", [
    (["--freqs-hz", "0,4"], "--freqs-hz"),
    (["--freqs-hz", "4", "--amplitude-mm-pk-pk", "-1"], "--amplitude-mm-pk-pk"),
    (["--freqs-hz", "4", "--mass-kg", "0"], "--mass-kg"),
    (["--freqs-hz", "4", "--c-n-s-per-mm", "-0.1"], "--c-n-s-per-mm"),
    (["--freqs-hz", "4", "--mu", "nan"], "--mu"),
    (["--freqs-hz", "4", "--mass-kg", "500"], "no stable equilibrium"),
    (["--freqs-hz", "4", "--equilibrium", "middle"], "--equilibrium"),
    (["--freqs-hz", "4", "--integrator", "warp_drive"], "warp_drive"),
])
def test_app_bad_input_exits_with_a_message_naming_the_parameter(args, match, capsys):
    assert main(["seed-000", "--quiet"] + args) == 2
    err = capsys.readouterr().err
    assert match in err and "Traceback" not in err


def test_app_unknown_parameter_set_is_refused(capsys):
    assert main(["no-such-set", "--freqs-hz", "4", "--quiet"]) == 2
    assert "no-such-set" in capsys.readouterr().err


def test_module_entry_point_runs():
    done = subprocess.run([sys.executable, "-m", "qzs_drake.sweep", "--help"], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0 and "--freqs-hz" in done.stdout and "--direction" in done.stdout
