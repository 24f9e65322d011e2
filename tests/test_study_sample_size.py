"""A study's sample size from the command line (issue 18 point 12) and the warning when it is
too small for Sobol' indices (point 3): ``--n`` and ``--seed`` override the study file's
``sampling``; a Saltelli study whose indices its own bootstrap intervals cannot resolve says
so, with the worst index's interval and the n that would resolve it."""

import json
import math

import numpy as np
import pandas as pd
import pytest

from qzs_drake.analyses.study import parse_study, run_study
from qzs_drake.analyses.study.sampling import Marginal, sample, sobol_indices, sobol_resolution
from qzs_drake.apps.study import main

PROG = "python -m qzs_drake.study"


def saltelli_doc(n=16, seed=0):
    """Two inputs of seed 000's statics (the mass and the disks' E), cheap: 101 path points."""
    return {"schema": "qzs-study/1", "name": "sobol", "model": "seed-000",
            "variables": [{"path": "mass_kg", "range": [10.7, 11.2]},
                          {"path": "stack.springs[*].youngs_modulus_gpa", "tied": True,
                           "distribution": {"type": "normal", "std_rel": 0.02}}],
            "sampling": {"method": "saltelli", "n": n, "seed": seed},
            "outputs": {"statics": {"n_points": 101}}}


def ishigami(x):
    return np.sin(x[:, 0]) + 7.0 * np.sin(x[:, 1]) ** 2 + 0.1 * x[:, 2] ** 4 * np.sin(x[:, 0])


def ishigami_indices(n, seed=1):
    pts = sample("saltelli", [Marginal("uniform", low=-math.pi, high=math.pi)] * 3, n, seed=seed)
    by = {}
    for p in pts:
        by.setdefault(p.block, []).append(p.values)
    f = {k: ishigami(np.array(v)) for k, v in by.items()}
    return sobol_indices(f["A"], f["B"], np.array([f[f"AB{i}"] for i in range(3)]))


# ------------------------------------------------------------------ --n and --seed
def test_n_and_seed_flags_set_the_sample(tmp_path, capsys):
    path = tmp_path / "s.json"
    path.write_text(json.dumps(saltelli_doc(n=64, seed=0)))
    assert main([str(path), "--out", str(tmp_path / "a"), "--workers", "1", "--no-plots", "-q", "--n", "8"]) == 0
    a = json.loads((tmp_path / "a" / "summary.json").read_text())
    assert a["n_designs"] == 8 * (2 + 2)  # N (d + 2) designs of a Saltelli design of N = 8
    assert main([str(path), "--out", str(tmp_path / "b"), "--workers", "1", "--no-plots", "-q", "--n", "8",
                 "--seed", "5"]) == 0
    ta = pd.read_csv(tmp_path / "a" / "results.csv")
    tb = pd.read_csv(tmp_path / "b" / "results.csv")
    assert len(tb) == len(ta) and not np.allclose(ta["mass_kg"], tb["mass_kg"])  # another seed, other points
    study = parse_study(path.read_text(), str(path))
    study.n, study.seed = 8, 5
    direct = run_study(study).table
    assert np.allclose(direct["mass_kg"], tb["mass_kg"])  # --n 8 --seed 5 is the file with n 8, seed 5


@pytest.mark.parametrize("argv, match", [
    (["--n", "0"], "--n"),
    (["--n", "x"], "--n"),
    (["--seed", "-1"], "--seed"),
    (["--n", "1"], "--n"),  # a Saltelli design needs n >= 2
])
def test_bad_n_or_seed_exit_2_naming_the_flag(tmp_path, capsys, argv, match):
    path = tmp_path / "s.json"
    path.write_text(json.dumps(saltelli_doc()))
    assert main([str(path), "--out", str(tmp_path / "o"), "--workers", "1", *argv]) == 2
    err = capsys.readouterr().err
    assert match in err and "Traceback" not in err
    assert not (tmp_path / "o").exists()


def test_a_grid_has_no_n(tmp_path, capsys):
    path = tmp_path / "g.json"
    path.write_text(json.dumps({"schema": "qzs-study/1", "name": "g", "model": "seed-000",
                                "variables": [{"path": "mass_kg", "values": [10.7]}],
                                "sampling": {"method": "grid"}, "outputs": {"statics": {"n_points": 101}}}))
    assert main([str(path), "--out", str(tmp_path / "o"), "--n", "16"]) == 2
    err = capsys.readouterr().err
    assert "--n" in err and "grid" in err and not (tmp_path / "o").exists()


def test_an_n_that_is_not_a_power_of_two_warns(tmp_path, capsys):
    path = tmp_path / "s.json"
    path.write_text(json.dumps(saltelli_doc()))
    assert main([str(path), "--out", str(tmp_path / "o"), "--workers", "1", "--no-plots", "-q", "--n", "12"]) == 0
    err = capsys.readouterr().err
    assert f"{PROG}: warning: sampling n = 12 is not a power of 2" in err and "16" in err, err


# ------------------------------------------------------------------ too small for Sobol' indices
def test_a_small_saltelli_study_warns_that_n_is_too_small(tmp_path, capsys):
    path = tmp_path / "s.json"
    path.write_text(json.dumps(saltelli_doc()))
    assert main([str(path), "--out", str(tmp_path / "o"), "--workers", "1", "--no-plots", "-q", "--n", "16"]) == 0
    err = capsys.readouterr().err
    line = next((ln for ln in err.splitlines() if "Sobol'" in ln), "")
    assert line.startswith(f"{PROG}: warning: Sobol' indices: n = 16 is too small"), err
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    # the warning quotes the study's own widest interval, and the n that the study itself reports
    res = summary["sobol_resolution"]
    assert res["resolved"] is False and res["n"] == 16
    out, order, name, est, (lo, hi) = res["widest"]
    entry = summary["sobol_indices"][out]  # the interval quoted is the study's own
    assert entry[order][name] == est and entry[f"{order}_ci95"][name] == [lo, hi]
    assert f"{name}: {est:.2f} [{lo:.2f}, {hi:.2f}]" in line and f"n = {res['n_needed']}" in line
    halves = sorted(0.5 * (e[f"{o}_ci95"][k][1] - e[f"{o}_ci95"][k][0]) for e in summary["sobol_indices"].values()
                    for o in ("first_order", "total") for k in e[o])
    assert res["median_half_width"] == pytest.approx(float(np.median([h for h in halves if h > 1e-12])))
    assert f"+/-{res['median_half_width']:.2f} wide at the median" in line
    assert res["n_needed"] >= 16 * (res["median_half_width"] / res["target_half_width"]) ** 2
    assert res["n_needed"] & (res["n_needed"] - 1) == 0  # a power of 2: the Sobol' points keep their balance
    assert any(w.startswith("Sobol' indices: n = 16") for w in summary["warnings"])


def test_negative_indices_are_named_in_the_warning():
    res = sobol_resolution({
        "y": {"first_order": {"a": -0.3, "b": 0.6}, "total": {"a": 0.1, "b": 0.8},
              "first_order_ci95": {"a": [-0.9, 0.2], "b": [0.3, 0.9]},
              "total_ci95": {"a": [0.0, 0.3], "b": [0.5, 1.1]}, "n": 16}}, n=16)
    assert res["resolved"] is False
    assert "y first-order index of a: -0.30 [-0.90, 0.20]" in res["warning"] and "1 of the 4 indices are negative" \
        in res["warning"]
    assert res["most_negative"] == ["y", "first_order", "a", -0.3, [-0.9, 0.2]]


def test_enough_rows_resolve_the_ishigami_indices_and_too_few_do_not():
    few = sobol_resolution({"y": _entry(ishigami_indices(16))}, n=16)
    many = sobol_resolution({"y": _entry(ishigami_indices(8192))}, n=8192)
    assert few["resolved"] is False and few["n_needed"] > 16
    assert many["resolved"] is True and many["warning"] is None
    assert many["median_half_width"] <= many["target_half_width"] < few["median_half_width"]


def _entry(res):
    names = ["x1", "x2", "x3"]
    return {"first_order": dict(zip(names, res["first_order"])), "total": dict(zip(names, res["total"])),
            "first_order_ci95": {k: [lo, hi] for k, lo, hi in zip(names, *res["first_order_ci95"])},
            "total_ci95": {k: [lo, hi] for k, lo, hi in zip(names, *res["total_ci95"])}, "n": res["n"]}
