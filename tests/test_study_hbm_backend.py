"""Issue 13 point 4: harmonic balance is a frequency-response backend of the studies,
registered when the module is imported (so pool and Dask workers have it) and preferred
by "auto"; it agrees with the time-domain stepped sine, an independent computation."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from qzs_drake.analyses.study import parse_study, run_study
from qzs_drake.analyses.study.frequency_response import FREQUENCY_RESPONSE_BACKENDS, resolve_backend
from qzs_drake.params.model_file import load_model

ROOT = Path(__file__).resolve().parents[1]


def _study(backend, masses, amplitude_mm_pk_pk, frequencies, direction="up"):
    return parse_study(json.dumps({
        "schema": "qzs-study/1", "name": "hbm backend", "model": "seed-000",
        "variables": [{"path": "mass_kg", "values": list(masses)}], "sampling": {"method": "grid"},
        "outputs": {"frequency_response": {"backend": backend, "frequencies_hz": frequencies,
                                           "amplitude_mm_pk_pk": amplitude_mm_pk_pk, "direction": direction}}}),
        "hbm.json")


def test_registered_at_import_and_preferred_by_auto():
    assert "harmonic_balance" in FREQUENCY_RESPONSE_BACKENDS
    assert resolve_backend("auto")[0] == "harmonic_balance"
    # a fresh interpreter (a worker) has it after importing the module alone
    code = ("import qzs_drake.analyses.study.frequency_response as fr; "
            "print(sorted(fr.FREQUENCY_RESPONSE_BACKENDS), fr.resolve_backend('auto')[0])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                         cwd=ROOT, env={"PYTHONPATH": str(ROOT), "PATH": ""}).stdout
    assert out.split() == ["['harmonic_balance',", "'stepped_sine']", "harmonic_balance"]


def test_peak_agrees_with_the_stepped_sine():
    # seed 000 at 10.7 kg (f_n 7.62 Hz) and 11.2 kg (4.60 Hz), 0.02 mm pk-pk: 0.25 Hz steps
    freqs = {"start": 3.0, "stop": 9.0, "num": 25}
    hb = run_study(_study("auto", [10.7, 11.2], 0.02, freqs)).table.set_index("mass_kg")
    ss = run_study(_study("stepped_sine", [10.7, 11.2], 0.02, freqs)).table.set_index("mass_kg")
    assert list(hb["frequency_response.backend"]) == ["harmonic_balance"] * 2
    for m in (10.7, 11.2):
        assert hb.loc[m, "status"] == "ok" and ss.loc[m, "status"] == "ok"
        assert hb.loc[m, "frequency_response.peak_transmissibility_db"] == pytest.approx(
            ss.loc[m, "frequency_response.peak_transmissibility_db"], abs=0.05)
        assert hb.loc[m, "frequency_response.peak_frequency_hz"] == pytest.approx(
            ss.loc[m, "frequency_response.peak_frequency_hz"], abs=0.25)
    assert hb.loc[10.7, "frequency_response.peak_frequency_hz"] == pytest.approx(7.62, abs=0.25)  # seed digest


def test_direction_amplitude_and_measure_reach_harmonic_balance(monkeypatch):
    import qzs_drake.analyses.hbm.sweep as sweep

    calls = []

    def fake_rows(params, freqs_hz, amplitude_m, direction="up", **kw):
        calls.append((list(freqs_hz), amplitude_m, direction))
        rows = []
        for way, bump in (("up", 1.0), ("down", 0.0)):
            if direction in (way, "both"):
                rows += [{"frequency_hz": f, "direction": way,
                          "transmissibility_db": {"first_harmonic": -f + bump, "rms": -f + 2 * bump,
                                                  "peak_to_peak": -f}} for f in freqs_hz]
        return rows

    monkeypatch.setattr(sweep, "hbm_sweep_rows", fake_rows)
    freqs = [2.0, 3.0, 4.0]
    for direction, measure, peak in (("up", "first_harmonic", -1.0), ("down", "first_harmonic", -2.0),
                                     ("both", "rms", 0.0), ("down", "rms", -2.0)):
        st = _study("harmonic_balance", [10.7], 0.3, freqs, direction)
        st.outputs["frequency_response"]["measure"] = measure
        row = run_study(st).table.iloc[0]
        assert row["frequency_response.peak_transmissibility_db"] == pytest.approx(peak)  # "both": the larger
        assert calls[-1] == (freqs, pytest.approx(0.15e-3), direction)  # 0.3 mm pk-pk = 0.15 mm 0-pk


def test_a_design_harmonic_balance_cannot_answer_falls_back_to_the_stepped_sine():
    # at 0.2 mm pk-pk harmonic balance finds no periodic solution from rest at 6.86 Hz (the
    # start of this range): hbm_sweep_rows answers that sweep in the time domain (each row says
    # so), and the design's peak is the stepped sine's
    from qzs_drake.analyses.hbm.sweep import hbm_sweep_rows

    freqs = [7.0, 7.5, 8.0]
    params = load_model("seed-000", mass_kg=10.7)
    rows = hbm_sweep_rows(params, freqs, 0.1e-3, "up")
    assert all(r["fallback"] == "time_domain" for r in rows)
    assert all(any("no periodic solution" in w for w in r["warnings"]) for r in rows)
    hb = run_study(_study("harmonic_balance", [10.7], 0.2, freqs)).table.iloc[0]
    ss = run_study(_study("stepped_sine", [10.7], 0.2, freqs)).table.iloc[0]
    assert hb["status"] == "ok"
    assert hb["frequency_response.peak_transmissibility_db"] == pytest.approx(
        ss["frequency_response.peak_transmissibility_db"], abs=0.05)


def test_quarter_car_agrees_with_the_stepped_sine():
    # the dMax quarter car, hub-driven, 10 mm 0-pk (seed 001's transmissibility)
    def study(backend):
        return parse_study(json.dumps({
            "schema": "qzs-study/1", "name": "qc", "model": "dmax",
            "variables": [{"path": "sprung_mass_kg", "values": [99.0]}], "sampling": {"method": "grid"},
            "outputs": {"frequency_response": {"backend": backend, "amplitude_mm_0_pk": 10.0,
                                               "frequencies_hz": [0.8, 1.0, 1.2, 1.5, 2.0, 3.0, 5.0, 8.0]}}}),
            "qc.json")

    hb = run_study(study("harmonic_balance")).table.iloc[0]
    ss = run_study(study("stepped_sine")).table.iloc[0]
    assert hb["status"] == ss["status"] == "ok"
    for col in ("peak_transmissibility_db", "isolation_start_frequency_hz"):
        assert hb[f"frequency_response.{col}"] == pytest.approx(ss[f"frequency_response.{col}"], abs=0.01)
