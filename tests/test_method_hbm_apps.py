"""``sweep --method hbm`` and ``compare --method hbm``: the harmonic-balance rows come through the
same commands and documents, and agree with the Drake stepped sine the commands use by default."""

import json
import math

from qzs_drake.apps.compare import main as compare_main
from qzs_drake.apps.sweep import main as sweep_main

DB = 0.05


def _sweep(tmp_path, method):
    out = tmp_path / f"{method}.json"
    assert sweep_main(["seed-000", "--mass-kg", "11.2", "--c-n-s-per-mm", "0.2", "--amplitude-mm-pk-pk", "0.5",
                       "--freqs-hz", "4,9,26", "--method", method, "--json", str(out), "--quiet"]) == 0
    return json.loads(out.read_text())


def test_sweep_method_hbm_gives_the_stepped_sine_rows(tmp_path):
    hb, td = _sweep(tmp_path, "hbm"), _sweep(tmp_path, "stepped_sine")
    assert hb["format"] == td["format"] and hb["settings"]["method"] == "hbm"
    assert [r["frequency_hz"] for r in hb["rows"]] == [r["frequency_hz"] for r in td["rows"]] == [4.0, 9.0, 26.0]
    for a, b in zip(hb["rows"], td["rows"]):
        assert set(b) <= set(a)  # every stepped-sine key, plus stability and branch keys
        assert a["stability"] == "stable"
        for k in ("first_harmonic", "peak_to_peak", "rms"):
            assert abs(a["transmissibility_db"][k] - b["transmissibility_db"][k]) < DB, (a["frequency_hz"], k)


def test_compare_method_hbm_finds_the_same_resonance(tmp_path):
    docs = {}
    for method in ("hbm", "stepped_sine"):
        js = tmp_path / f"{method}.json"
        assert compare_main(["dmax", "--method", method, "--no-roads", "--no-bump", "--no-plots", "--amplitudes-mm", "5",
                             "--n-frequencies", "16", "--json", str(js), "--quiet", "--jobs", "1"]) == 0
        docs[method] = json.loads(js.read_text())
    assert docs["hbm"]["settings"]["sweep_method"] == "hbm"
    hb, td = (d["models"]["dmax"] for d in (docs["hbm"], docs["stepped_sine"]))
    assert len(hb["transmissibility"]) == len(td["transmissibility"]) == 2  # up and down
    for a, b in zip(hb["transmissibility"], td["transmissibility"]):
        assert a["direction"] == b["direction"] and a["frequency_hz"] == b["frequency_hz"]
        for x, y in zip(a["rms_ratio"], b["rms_ratio"]):
            assert abs(20 * math.log10(x / y)) < DB, (a["direction"], a["frequency_hz"])
    assert abs(hb["resonance"]["5"]["frequency_hz"] / td["resonance"]["5"]["frequency_hz"] - 1) < 1e-3
