"""The quarter car by harmonic balance against the Drake stepped sine that ``compare`` uses."""

import numpy as np

from qzs_drake.analyses.hbm.sweep import hbm_sweep_rows, hbm_transmissibility_curves
from qzs_drake.analyses.quarter_car_rig import (QUARTER_CAR_SWEEP_SETTINGS, quarter_car_rig,
                                                transmissibility_curves)
from qzs_drake.analyses.stepped_sine import stepped_sine_sweep
from qzs_drake.params.model_file import load_model

DB = 0.05


def test_dmax_5mm_hub_driven_matches_the_stepped_sine():
    """dmax, 5 mm hub amplitude, 12 log-spaced frequencies 0.3-15 Hz, up: the RMS transmissibility
    (seed 001's definition) of every HB row within 0.05 dB of the stepped sine's."""
    model = load_model("dmax")
    freqs = np.geomspace(0.3, 15.0, 12)
    rows = hbm_sweep_rows(model, freqs, 5e-3, "up", excitation="hub")
    (curve,) = transmissibility_curves(model, 5.0, freqs, "up")
    hb_db = np.array([r["transmissibility_db"]["rms"] for r in rows])
    assert np.max(np.abs(hb_db - 20 * np.log10(curve.ratio))) < DB
    assert all(r["stability"] == "stable" and r["converged_in_h"] for r in rows)
    (hb_curve,) = hbm_transmissibility_curves(model, 5.0, freqs, "up")  # compare's curve type
    assert np.allclose(20 * np.log10(hb_curve.ratio), hb_db) and hb_curve.direction == "up"


def test_dmax_5mm_road_driven_matches_the_stepped_sine():
    """The road-driven quarter car (tyre as a smoothed contact), chassis over wheel displacement,
    at three frequencies around the two modes: within 0.05 dB of the stepped sine."""
    model = load_model("dmax")
    freqs = [1.0, 3.0, 9.0]
    rows = hbm_sweep_rows(model, freqs, 5e-3, "up", excitation="road")
    td = stepped_sine_sweep(quarter_car_rig(model, excitation="road"), freqs, 5e-3, "up",
                            QUARTER_CAR_SWEEP_SETTINGS, analyse_components=False).as_dicts()
    for r, t in zip(rows, td):
        for k in ("first_harmonic", "rms"):
            assert abs(r["transmissibility_db"][k] - t["transmissibility_db"][k]) < DB, (r["frequency_hz"], k)


def test_tyre_lift_off_is_flagged_and_matches_the_plant_with_its_hard_contact():
    """Road-driven dmax at 30 mm and 9 Hz: the tyre is off the road for about 60 % of the period.
    The row says so, its H check converges, and it equals Drake's stepped sine (the plant's hard
    max(0, .) contact, long settle, 128 samples per period) within 0.01 dB."""
    from qzs_drake.analyses.stepped_sine import SweepSettings

    # the subject is the tyre's lift-off: without the bump/rebound stops (which this orbit reaches)
    model = load_model("dmax").without_element("end_stops")
    (row,) = hbm_sweep_rows(model, [9.0], 30e-3, "up", excitation="road", time_domain_fallback=False)
    assert any("lifts off" in w for w in row["warnings"]) and row["converged_in_h"]
    (td,) = stepped_sine_sweep(quarter_car_rig(model, excitation="road"), [9.0], 30e-3, "up",
                               SweepSettings(settle_periods=20, record_periods=8, samples_per_period=128,
                                             max_periods=400), analyse_components=False).as_dicts()
    for k in ("first_harmonic", "peak_to_peak", "rms"):
        assert abs(row["transmissibility_db"][k] - td["transmissibility_db"][k]) < 0.01, k


def test_with_its_end_stops_the_road_driven_car_still_matches_the_stepped_sine():
    """The shipped dmax has bump and rebound stops: road-driven at 30 mm and 9 Hz (tyre off the road
    about 60 % of the period) harmonic balance finds the orbit (the start ramps the amplitude from
    the previous step's solution) and equals the plant within 0.01 dB."""
    from qzs_drake.analyses.stepped_sine import SweepSettings

    model = load_model("dmax")
    assert model.elements_of_type("end_stops")
    (row,) = hbm_sweep_rows(model, [9.0], 30e-3, "up", excitation="road", time_domain_fallback=False)
    assert row["converged_in_h"]
    (td,) = stepped_sine_sweep(quarter_car_rig(model, excitation="road"), [9.0], 30e-3, "up",
                               SweepSettings(settle_periods=20, record_periods=8, samples_per_period=128,
                                             max_periods=400), analyse_components=False).as_dicts()
    for k in ("first_harmonic", "peak_to_peak", "rms"):
        assert abs(row["transmissibility_db"][k] - td["transmissibility_db"][k]) < 0.01, k
