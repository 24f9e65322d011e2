"""Studies on the one model (issue 15): every design is a RigModel whatever its file's format, the
output groups follow what the model has, a design's hash is the whole design, and the three
shipped qzs-model/1 models run through ``python -m qzs_drake.study``."""

import ast
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from qzs_drake.analyses.study import load_study, parse_study, run_study
from qzs_drake.analyses.study.runner import make_tasks
from qzs_drake.errors import InputError
from qzs_drake.params.model_file import load_model, model_document, write_model

ROOT = Path(__file__).resolve().parents[1]
G = 9.81
K_STACK_N_PER_MM = 24.53  # seed digest: seed 000's stack at 10.7 kg
F_N_SEED_HZ = 7.620  # seed digest


def _study(model, variables, outputs, name="t", where="t.json", base_dir=None, method="grid"):
    return parse_study(json.dumps({"schema": "qzs-study/1", "name": name, "model": model, "variables": variables,
                                   "sampling": {"method": method}, "outputs": outputs}, indent=1), where,
                       base_dir=base_dir)


def _linear_t_db(f_hz, k_n_per_m, m_kg, c_n_s_per_m):
    """Base-excitation transmissibility of a linear 1-DOF isolator (dB)."""
    w = 2 * math.pi * f_hz
    num = k_n_per_m ** 2 + (c_n_s_per_m * w) ** 2
    den = (k_n_per_m - m_kg * w * w) ** 2 + (c_n_s_per_m * w) ** 2
    return 10.0 * math.log10(num / den)


# ------------------------------------------------------------------ the three shipped models, by the command
NEW_MODELS = {
    "two-mass-isolator": [{"path": "elements[name=mount].k_n_per_mm", "values": [100.0, 150.0]}],
    "oblique-spring-isolator": [{"path": "elements[0].oblique_stiffness_n_per_mm", "values": [4.2, 4.25]}],
    # at seed 000's 10.7 kg, whatever mass the shipped file has (the seed digest's figures are at 10.7 kg)
    "bouc-wen-isolator": [{"path": "elements[name=hysteresis].k_n_per_mm", "values": [10.0, 20.0]},
                          {"path": "bodies[name=mass].mass_kg", "values": [10.7]}],
}
FREQUENCIES = {"two-mass-isolator": [4.0, 6.0, 7.0, 8.0, 10.0, 20.0, 40.0],
               "oblique-spring-isolator": [1.0, 2.0, 3.0],
               "bouc-wen-isolator": [5.0, 7.0, 8.0, 9.0, 10.0, 14.0]}


@pytest.fixture(scope="module")
def command_results(tmp_path_factory):
    """Each new shipped model through ``python -m qzs_drake.study`` (statics, linear, frequency response)."""
    out = {}
    env = dict(os.environ, PYTHONPATH=str(ROOT), MPLBACKEND="Agg")
    for model, variables in NEW_MODELS.items():
        tmp = tmp_path_factory.mktemp(model)
        study = tmp / "study.json"
        study.write_text(json.dumps({
            "schema": "qzs-study/1", "name": model, "model": model, "variables": variables,
            "sampling": {"method": "grid"},
            "outputs": {"statics": {}, "linear": {},
                        "frequency_response": {"frequencies_hz": FREQUENCIES[model], "amplitude_mm_pk_pk": 0.1,
                                               "t_at_hz": FREQUENCIES[model]}}}, indent=1))
        proc = subprocess.run([sys.executable, "-m", "qzs_drake.study", str(study), "--out", str(tmp / "out"),
                               "--workers", "1", "--quiet", "--no-plots", "--json", "-"],
                              capture_output=True, text=True, env=env, timeout=900)
        assert proc.returncode == 0, proc.stderr
        summary = json.loads(proc.stdout)
        table = pd.read_csv(tmp / "out" / "results.csv").set_index(variables[0]["path"])
        out[model] = (summary, table)
    return out


@pytest.mark.parametrize("model", sorted(NEW_MODELS))
def test_new_shipped_models_run_through_the_command(command_results, model):
    summary, table = command_results[model]
    assert summary["summary"]["status_counts"] == {"ok": 2}
    assert (table["groups_computed"] == "statics linear frequency_response").all()
    assert (table["frequency_response.backend"] == "harmonic_balance").all()
    for col in summary["summary"]["outputs"]:
        assert col in table.columns
    assert table.filter(like="linear.").notna().all().all()


def _document(model):
    return json.loads((ROOT / "qzs_drake" / "params" / f"{model}.json").read_text())


def test_two_mass_isolator_statics_and_modes(command_results):
    _, t = command_results["two-mass-isolator"]
    masses = {b["name"]: b["mass_kg"] for b in _document("two-mass-isolator")["bodies"]}
    m, m_frame = masses["mass"], masses["frame"]
    assert m == 10.7  # the seed digest's stiffness below is at 10.7 kg
    for k in (100.0, 150.0):
        row = t.loc[k]
        # the mount carries both weights, the stack the mass's (statics, closed form)
        assert row["statics.mount_force_n"] == pytest.approx((m + m_frame) * G, rel=1e-9)
        assert row["statics.mount_deflection_mm"] == pytest.approx((m + m_frame) * G / k, rel=1e-6)
        assert row["statics.mount_stiffness_n_per_mm"] == pytest.approx(k, rel=1e-6)
        assert row["statics.load_n"] == pytest.approx(m * G, rel=1e-12)
        assert row["statics.stack_force_n"] == pytest.approx(m * G, rel=1e-9)
        assert row["statics.tangent_stiffness_n_per_mm"] == pytest.approx(K_STACK_N_PER_MM, abs=0.01)
        assert row["statics.frame_position_mm"] == pytest.approx(-row["statics.mount_deflection_mm"], rel=1e-9)
        # the undamped 2-DOF frequencies of M = diag(m, m_frame), K from the stack's 24.53 N/mm and the mount
        ks, km = K_STACK_N_PER_MM * 1e3, k * 1e3
        M, K = np.diag([m, m_frame]), np.array([[ks, -ks], [-ks, ks + km]])
        f = np.sqrt(np.sort(np.linalg.eigvals(np.linalg.solve(M, K)).real)) / (2 * math.pi)
        assert row["linear.f1_hz"] == pytest.approx(f[0], rel=5e-3)
        assert row["linear.f2_hz"] == pytest.approx(f[1], rel=5e-3)
        assert 0 < row["linear.zeta1"] < row["linear.zeta2"] < 1
        assert 0.8 * f[0] < row["frequency_response.peak_frequency_hz"] < 1.2 * f[0]
    # a stiffer mount moves the frame mode up, towards 40 Hz: less isolation there
    assert t.loc[150.0, "frequency_response.transmissibility_db_at_40hz"] > \
        t.loc[100.0, "frequency_response.transmissibility_db_at_40hz"]


def test_oblique_spring_isolator_at_its_qzs_point(command_results):
    _, t = command_results["oblique-spring-isolator"]
    doc = _document("oblique-spring-isolator")
    m = doc["bodies"][0]["mass_kg"]
    mech, damper = (next(e for e in doc["elements"] if e["type"] == kind) for kind in ("oblique_spring", "viscous"))
    c = damper["c_n_s_per_mm"] * 1e3
    assert mech["vertical_preload_n"] == pytest.approx(m * G)  # sized so: the mass rests at the QZS point
    for k_h in (4.2, 4.25):
        row = t.loc[k_h]
        # seed 001: where the oblique springs are horizontal K = K_v - n K_h (L0 / a - 1); P_v = m g rests there
        k = (mech["vertical_stiffness_n_per_mm"] - mech["n_oblique"] * k_h
             * (mech["oblique_free_length_mm"] / mech["half_span_mm"] - 1.0)) * 1e3
        assert row["statics.mass_position_mm"] == pytest.approx(0.0, abs=1e-6)
        assert row["statics.mechanism_force_n"] == pytest.approx(m * G, rel=1e-9)
        assert row["statics.mechanism_stiffness_n_per_mm"] == pytest.approx(k * 1e-3, rel=1e-4)
        assert row["linear.tangent_stiffness_n_per_mm"] == pytest.approx(k * 1e-3, rel=1e-4)
        assert row["linear.undamped_natural_frequency_hz"] == pytest.approx(math.sqrt(k / m) / (2 * math.pi), rel=1e-4)
        assert row["linear.damping_ratio"] == pytest.approx(c / (2 * math.sqrt(k * m)), rel=1e-3)
        # 0.05 mm 0-pk is far inside the mechanism's near-linear stroke: the linear 1-DOF transmissibility
        for f in FREQUENCIES["oblique-spring-isolator"]:
            label = f"{f:g}".replace(".", "p")
            assert row[f"frequency_response.transmissibility_db_at_{label}hz"] == pytest.approx(
                _linear_t_db(f, k, m, c), abs=0.05)


def test_bouc_wen_isolator_stack_and_hysteresis(command_results):
    _, t = command_results["bouc-wen-isolator"]
    alpha = next(e for e in _document("bouc-wen-isolator")["elements"] if e["type"] == "bouc_wen")["alpha"]
    for k_h in (10.0, 20.0):
        row = t.loc[k_h]
        # the stack carries the load (the hysteresis is relaxed at rest, z = 0): seed 000's figures
        assert row["statics.load_n"] == pytest.approx(10.7 * G, rel=1e-12)
        assert row["statics.tangent_stiffness_n_per_mm"] == pytest.approx(K_STACK_N_PER_MM, abs=0.01)
        assert row["statics.hysteresis_force_n"] == pytest.approx(alpha * k_h * row["statics.hysteresis_deflection_mm"],
                                                                  abs=1e-9)
        assert row["linear.undamped_natural_frequency_hz"] == pytest.approx(F_N_SEED_HZ, abs=0.002)
        # linearised at z = 0 the hysteresis is a spring k through its state: f = sqrt((k_s + k_h) / m) / 2 pi
        f_lin = math.sqrt((K_STACK_N_PER_MM + k_h) * 1e3 / 10.7) / (2 * math.pi)
        assert row["linear.natural_frequency_hz"] == pytest.approx(f_lin, rel=2e-3)
        assert 0.95 * F_N_SEED_HZ < row["frequency_response.peak_frequency_hz"] < 1.05 * f_lin


# ------------------------------------------------------------------ any format is a study's model
def test_a_calibrations_model_json_is_a_study_model(tmp_path):
    """A calibration's model.json (qzs-model/1 with provenance): paths by index or by element name."""
    write_model(load_model("seed-000"), tmp_path / "model.json",
                provenance={"calibration": {"report": "report.json", "n_runs": 3}})
    st = _study("model.json", [{"path": "bodies[0].mass_kg", "values": [10.7, 11.2]}],
                {"statics": {"n_points": 201}, "linear": {}}, base_dir=str(tmp_path))
    t = run_study(st).table.set_index("bodies[0].mass_kg")
    assert (t["status"] == "ok").all()
    # seed digest: 10.7 kg -> 24.53 N/mm, 7.620 Hz; 11.2 kg -> 9.34 N/mm, 4.60 Hz
    assert t.loc[10.7, "statics.tangent_stiffness_n_per_mm"] == pytest.approx(24.53, abs=0.01)
    assert t.loc[10.7, "linear.undamped_natural_frequency_hz"] == pytest.approx(7.620, abs=0.002)
    assert t.loc[11.2, "linear.tangent_stiffness_n_per_mm"] == pytest.approx(9.34, abs=0.01)
    by_name = _study("model.json", [{"path": "elements[name=stack].springs[*].thickness_mm", "values": [0.5, 0.45],
                                     "tied": True}], {"statics": {"n_points": 201}}, base_dir=str(tmp_path))
    t2 = run_study(by_name).table.set_index("elements[name=stack].springs[*].thickness_mm")
    assert t2.loc[0.5, "statics.tangent_stiffness_n_per_mm"] == pytest.approx(24.53, abs=0.01)
    assert t2.loc[0.45, "statics.max_h_over_t"] == pytest.approx(0.705 / 0.45, rel=1e-12)


def test_every_format_gives_the_same_design(tmp_path):
    """seed-000.json (qzs-disk-stack/1) and its qzs-model/1 document: the same outputs."""
    write_model(load_model("seed-000"), tmp_path / "seed.json")
    outputs = {"statics": {"n_points": 201}, "linear": {}}
    old = run_study(_study("seed-000", [{"path": "stack.springs[0].cone_height_mm", "values": [0.70, 0.72]}],
                           outputs)).table
    new = run_study(_study("seed.json", [{"path": "elements[0].springs[0].cone_height_mm", "values": [0.70, 0.72]}],
                           outputs, base_dir=str(tmp_path))).table
    cols = [c for c in old.columns if c.startswith(("statics.", "linear."))]
    assert (old["status"] == "ok").all()
    pd.testing.assert_frame_equal(old[cols], new[cols], rtol=1e-12)


# ------------------------------------------------------------------ the hash is the whole design
def test_the_design_hash_is_the_whole_design(tmp_path):
    doc = model_document(load_model("two-mass-isolator"))
    path = tmp_path / "m.json"

    def keys(document, variable="elements[name=mount].k_n_per_mm", values=(150.0, 150.0, 120.0)):
        path.write_text(json.dumps(document))
        st = _study("m.json", [{"path": variable, "values": list(values)}], {"statics": {}}, base_dir=str(tmp_path))
        return make_tasks(st)[1]

    base = keys(doc)
    assert base[0] == base[1] != base[2]  # the same design is computed once; an edited parameter is another
    edited = json.loads(json.dumps(doc))
    edited["elements"][1]["c_n_s_per_mm"] = 0.06  # an element parameter the variables do not touch
    assert keys(edited)[0] != base[0]
    renamed = json.loads(json.dumps(doc))  # an element's name is part of the design (nodes, columns)
    renamed["elements"][3]["name"] = "mount_dashpot"
    assert keys(renamed)[0] != base[0]
    retold = json.loads(json.dumps(doc))  # top-level text changes no number
    retold["description"], retold["name"] = "another text", "another-name"
    assert keys(retold)[0] == base[0]


# ------------------------------------------------------------------ groups by what the model has
def test_output_groups_follow_what_the_model_has(tmp_path):
    for model, groups in (("seed-000", {"statics", "linear", "frequency_response"}),
                          ("two-mass-isolator", {"statics", "linear", "frequency_response"}),
                          ("dmax", {"statics", "linear", "frequency_response", "ride"})):
        assert set(_study(model, _any_variable(model), {"statics": {}}).groups) == groups
    with pytest.raises(InputError, match=r"outputs\.ride.*not a quarter car"):
        _study("two-mass-isolator", _any_variable("two-mass-isolator"), {"ride": {"bump_amplitude_mm": 50}})
    doc = model_document(load_model("oblique-spring-isolator"))
    del doc["transmissibility"]
    (tmp_path / "quiet.json").write_text(json.dumps(doc))
    with pytest.raises(InputError, match=r"outputs\.frequency_response.*transmissibility"):
        _study("quiet.json", [{"path": "bodies[0].mass_kg", "values": [100.0]}],
               {"frequency_response": {"frequencies_hz": [1, 2, 3], "amplitude_mm_pk_pk": 0.1}},
               base_dir=str(tmp_path))
    # the disk-stack options belong to a model with a disk stack
    with pytest.raises(InputError, match=r"outputs\.statics\.n_points.*unknown key"):
        _study("oblique-spring-isolator", _any_variable("oblique-spring-isolator"), {"statics": {"n_points": 201}})


def _any_variable(model):
    return [{"path": {"seed-000": "mass_kg", "dmax": "sprung_mass_kg"}.get(model, "bodies[0].mass_kg"),
             "values": [load_model(model).bodies[0].mass_kg]}]


def test_a_design_with_no_static_equilibrium_has_empty_outputs():
    # the oblique-spring isolator at 300 kg: the vertical spring's preload (981 N) and K_v would put the
    # mass 116 mm below the horizontal position, beyond the +/-80 mm stroke: no static equilibrium
    st = _study("oblique-spring-isolator", [{"path": "bodies[0].mass_kg", "values": [100.0, 300.0]}],
                {"statics": {}, "linear": {}, "frequency_response": {"frequencies_hz": [1.0, 2.0, 3.0],
                                                                    "amplitude_mm_pk_pk": 0.1}})
    t = run_study(st).table.set_index("bodies[0].mass_kg")
    assert (t["status"] == "ok").all()
    assert bool(t.loc[100.0, "statics.has_static_equilibrium"])
    assert not bool(t.loc[300.0, "statics.has_static_equilibrium"])
    assert t.loc[300.0, ["statics.mass_position_mm", "linear.natural_frequency_hz",
                         "frequency_response.peak_transmissibility_db"]].isna().all()
    assert t.loc[100.0, ["statics.mass_position_mm", "linear.natural_frequency_hz",
                         "frequency_response.peak_transmissibility_db"]].notna().all()


# ------------------------------------------------------------------ the shipped study over a new model
def test_shipped_two_mass_study_loads():
    st = load_study("two-mass-mount-stiffness")
    assert st.model.name == "two-mass-isolator" and len(st.designs()) == 6
    assert "frequency_response.transmissibility_db_at_40hz" in st.output_columns()
    assert "linear.f2_hz" in st.output_columns() and "statics.mount_deflection_mm" in st.output_columns()


# ------------------------------------------------------------------ structure
STUDY = ROOT / "qzs_drake" / "analyses" / "study"
LAZY_OPTIONAL = {"distributed", "pandas", "pyarrow", "tqdm"}  # optional extras, imported when used


def _imports(path):
    tree = ast.parse(path.read_text())
    top, local = set(), []
    for node in ast.walk(tree):
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            names = [node.module] if isinstance(node, ast.ImportFrom) else [a.name for a in node.names]
            if node in tree.body:
                top.update(n for n in names if n)
            else:
                local.extend(n for n in names if n)
    return top, local


def test_the_study_package_has_no_import_circle_and_no_local_imports():
    graph = {}
    for path in sorted(STUDY.glob("*.py")) + [ROOT / "qzs_drake" / "apps" / "study.py"]:
        top, local = _imports(path)
        bad = [n for n in local if n.split(".")[0] not in LAZY_OPTIONAL]
        assert not bad, f"{path.name}: function-local imports {bad}"
        if path.parent == STUDY:
            graph[path.stem] = {n.rsplit(".", 1)[-1] for n in top if n.startswith("qzs_drake.analyses.study.")}
    seen, stack = set(), []

    def visit(m):
        assert m not in stack, f"import circle: {' -> '.join(stack + [m])}"
        if m in seen or m not in graph:
            return
        stack.append(m)
        for n in graph[m]:
            visit(n)
        stack.pop()
        seen.add(m)

    for m in graph:
        visit(m)
