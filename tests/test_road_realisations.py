"""Several realisations of each random road, the mean and a 95 % Student-t interval of each ride
metric (issue 19 item 5): the interval against the t distribution, a small comparison with two seeds."""

import dataclasses
import json
import math

import numpy as np
import pytest
from scipy import stats

from qzs_drake import schemas
from qzs_drake.analyses.quarter_car_comparison import (DEFAULT_BAND_ROAD_CLASS, DEFAULT_BAND_SPEED_M_S, ROAD_WARMUP_S,
                                                     Settings, _tasks)
from qzs_drake.analyses.ride_metrics import RideMetrics, ride_metrics, simulate_ride
from qzs_drake.analyses.road_realisations import mean_ride_metrics, t_interval
from qzs_drake.apps.compare import main
from qzs_drake.errors import InputError
from qzs_drake.params.model_file import load_model
from qzs_drake.physics.road_profiles import band_limited_road

# two-sided 95 % quantiles t_{0.975, df} from the printed t table (e.g. Montgomery & Runger, Table V)
T_TABLE_0975 = {1: 12.706, 2: 4.303, 4: 2.776, 9: 2.262}


@pytest.mark.parametrize("values", [[1.0, 2.0], [1.0, 2.0, 3.0], [0.3, 0.31, 0.29, 0.35, 0.33],
                                    list(np.linspace(-1.0, 4.0, 10) ** 2)])
def test_the_interval_is_students(values):
    r = t_interval(values)
    n = len(values)
    mean, s = sum(values) / n, math.sqrt(sum((v - sum(values) / n) ** 2 for v in values) / (n - 1))
    half_table = T_TABLE_0975[n - 1] * s / math.sqrt(n)
    lo, hi = stats.t.interval(0.95, n - 1, loc=mean, scale=s / math.sqrt(n))
    assert r["mean"] == pytest.approx(mean, rel=1e-12)
    assert (r["ci95_low"], r["ci95_high"]) == pytest.approx((lo, hi), rel=1e-9, abs=1e-12)
    assert r["ci95_high"] - r["mean"] == pytest.approx(half_table, rel=2e-4)  # the table's 4 digits
    assert r["n"] == n and r["values"] == pytest.approx(values)


def test_one_realisation_has_no_width_and_bad_input_is_named():
    assert t_interval([0.7]) == {"mean": 0.7, "ci95_low": 0.7, "ci95_high": 0.7, "n": 1, "values": [0.7]}
    with pytest.raises(InputError, match="no values"):
        t_interval([])
    with pytest.raises(InputError, match="non-finite"):
        t_interval([1.0, float("nan")])


def _road_metrics(model, seed, length_m):
    road = band_limited_road(1.0, 3.5, DEFAULT_BAND_ROAD_CLASS, DEFAULT_BAND_SPEED_M_S, length_m, seed=seed)
    return ride_metrics(simulate_ride(model, road), ROAD_WARMUP_S)


def test_realisations_are_tasks_and_the_metrics_their_mean(tmp_path, capsys):
    """Two seeds of a short band road on dmax: two tasks; the JSON's values are the two seeds'
    metrics computed directly, its mean (the row's value) their mean, its interval Student's; the
    table shows mean ± half-width; the warnings are the union."""
    s = Settings(roads=("band_1_3p5hz", "iso_C_25mps"), road_seeds=4, sweep=False, bump=False)
    road_tasks = [t[1] for t in _tasks({"dmax": load_model("dmax")}, s) if t[0] == "road"]
    assert sorted(road_tasks) == sorted((("dmax", r, k) for r in s.roads for k in range(4)))

    js = tmp_path / "t.json"
    assert main(["dmax", "--no-sweep", "--no-bump", "--roads", "band_1_3p5hz", "--road-length-m", "75",
                 "--road-seed", "7", "--road-seeds", "2", "--jobs", "1", "--no-plots", "--json", str(js)]) == 0
    out = capsys.readouterr().out
    doc = json.loads(js.read_text())
    assert schemas.problems(doc, doc["format"]) == []
    m = doc["models"]["dmax"]
    assert doc["settings"]["road_seeds"] == 2 and doc["settings"]["road_seed"] == 7
    iv = m["road_intervals"]["band_1_3p5hz"]
    car = load_model("dmax")
    direct = [_road_metrics(car, seed, 75.0) for seed in (7, 8)]
    for name in ("attenuation", "comfort_wk_rms_m_s2", "comfort_vdv_m_s1_75", "suspension_travel_rms_mm",
                 "tyre_load_rms_n"):
        vals = [getattr(d, name) for d in direct]
        assert iv[name]["values"] == pytest.approx(vals, rel=1e-9), name
        assert iv[name]["n"] == 2
        lo, hi = stats.t.interval(0.95, 1, loc=np.mean(vals), scale=np.std(vals, ddof=1) / math.sqrt(2))
        assert (iv[name]["ci95_low"], iv[name]["ci95_high"]) == pytest.approx((lo, hi), rel=1e-9)
    # the existing keys keep their meaning, now the mean over the realisations
    assert m["road_attenuation"]["band_1_3p5hz"] == pytest.approx(np.mean([d.attenuation for d in direct]))
    assert m["comfort_wk_rms_m_s2"] == pytest.approx(np.mean([d.comfort_wk_rms_m_s2 for d in direct]))
    static_n = sum(car.masses_kg) * car.gravity_m_s2
    assert m["dynamic_tyre_load_ratio"] == pytest.approx(np.mean([d.tyre_load_rms_n for d in direct]) / static_n)
    assert iv["dynamic_tyre_load_ratio"]["ci95_high"] == pytest.approx(iv["tyre_load_rms_n"]["ci95_high"] / static_n)
    half = (iv["attenuation"]["ci95_high"] - iv["attenuation"]["ci95_low"]) / 2
    assert f"{m['road_attenuation']['band_1_3p5hz']:.3f} ± {half:.3f}" in out
    assert "over 2 random-phase realisations" in out
    union = {w for d in direct for w in d.warnings}
    assert set(m["roads"]["band_1_3p5hz"]["warnings"]) == union


def test_the_mean_metrics_union_the_warnings():
    base = RideMetrics(attenuation=0.0, chassis_acc_rms_m_s2=0.5, wheel_acc_rms_m_s2=2.0, comfort_wk_rms_m_s2=0.5,
                       comfort_class="x", suspension_travel_rms_mm=10.0, suspension_travel_max_mm=30.0,
                       tyre_load_rms_n=100.0, tyre_off_road_fraction=0.0, window_s=(2.0, 5.0),
                       comfort_vdv_m_s1_75=1.0, comfort_mtvv_m_s2=0.8, comfort_crest_factor=3.0)
    a = dataclasses.replace(base, attenuation=0.2, warnings=("the tyre is off the ground 1 % of the time",))
    b = dataclasses.replace(base, attenuation=0.4, warnings=("stop contact",))
    m = mean_ride_metrics([a, b])
    assert m.attenuation == pytest.approx(0.3) and m.warnings == (a.warnings[0], "stop contact")
    assert m.comfort_class == "a little uncomfortable"  # ISO 2631-1: 0.315-0.63 m/s^2 (now the mean's class)
    assert mean_ride_metrics([a]) is a
