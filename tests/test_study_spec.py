"""Study files: the strict parser, design-variable paths, DIN EN 16983 tolerances."""

import json

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from qzs_drake.analyses.study import load_study, parse_study, shipped_studies
from qzs_drake.analyses.study import paths as P
from qzs_drake.analyses.study.jsonpos import loads_with_lines
from qzs_drake.analyses.study.tolerances import deviation_mm, tolerance_band_mm
from qzs_drake.errors import InputError
from qzs_drake.params.loading import read_json, resolve_parameter_file

SEED = read_json(resolve_parameter_file("seed-000", "qzs-disk-stack/1"))


def study_text(**changes):
    base = {"schema": "qzs-study/1", "name": "t", "model": "seed-000",
            "variables": [{"path": "mass_kg", "values": [10.7, 11.2]}],
            "sampling": {"method": "grid"}, "outputs": {"statics": {}}}
    base.update(changes)
    return json.dumps(base, indent=1)


def refused(text, *fragments):
    with pytest.raises(InputError) as exc:
        parse_study(text, "my.json")
    msg = str(exc.value)
    assert msg.startswith("my.json: "), msg
    for f in fragments:
        assert f in msg, msg
    return msg


# ------------------------------------------------------------------ shipped
def test_shipped_studies_load():
    names = shipped_studies()
    assert {"seed-000-tolerance", "dmax-damping-kh"} <= set(names)
    tol = load_study("seed-000-tolerance")
    # 2 disks x (t, l0, De, Di, E) + mass = 11 variables in 6 entries; Saltelli N (G + 2) designs
    assert len(tol.variables) == 11 and len(tol.sensitivity_groups) == 6
    assert len(tol.designs()) == tol.n * (6 + 2)
    assert load_study("dmax-damping-kh").method == "grid"


# ------------------------------------------------------------------ refusals
def test_json_errors_name_line_and_column():
    msg = refused('{"schema": "qzs-study/1",\n "name": "t",\n "model": }', "line 3")
    assert "expected a value" in msg
    refused('{"a": 1, "a": 2}', "line 1", "appears twice")
    refused('{"a": NaN}', "line 1")


@pytest.mark.parametrize("changes, fragments", [
    ({"schema": "qzs-study/2"}, ["line 2", "schema"]),
    ({"model": "no-such-model"}, ["model", "no-such-model"]),
    ({"variables": [{"path": "stack.springs[5].thickness_mm", "values": [0.5]}]},
     ["variables[0].path", "out of range"]),
    ({"variables": [{"path": "mass_kgg", "values": [1.0]}]}, ["variables[0].path", "no key 'mass_kgg'"]),
    ({"variables": [{"path": "mass_kg", "range": [10, 11]}]}, ["variables[0]", "steps"]),
    ({"variables": [{"path": "mass_kg", "values": [10, 11], "colour": 1}]}, ["variables[0].colour", "unknown key"]),
    ({"sampling": {"method": "sobol"}}, ["sampling", "'n'"]),
    ({"sampling": {"method": "grid", "n": 4}}, ["sampling.n"]),
    ({"sampling": {"method": "grid", "groups": "entries"}}, ["sampling.groups", "saltelli"]),
    ({"sampling": {"method": "lhs", "n": 8}}, ["variables[0].values", "grid"]),
    ({"outputs": {"statics": {"qzs_threshold_n_per_mm": -1}}}, ["outputs.statics.qzs_threshold_n_per_mm", ">"]),
    ({"outputs": {"ride": {}}}, ["outputs.ride", "unknown key"]),
    ({"outputs": {}}, ["outputs", "at least one"]),
    ({"targets": [{"label": "x", "conditions": [{"output": "statics.nope", "max": 1}]}]},
     ["targets[0].conditions[0].output", "not an output"]),
    ({"variables": [{"path": "mass_kg", "values": [10.7]}, {"path": "mass_kg", "values": [11.0]}]},
     ["variables[1].path", "already set"]),
    ({"variables": [{"path": "stack.springs[0].youngs_modulus_gpa", "tolerance": "DIN EN 16983"}],
      "sampling": {"method": "monte_carlo", "n": 4}}, ["variables[0].path", "tolerances apply"]),
])
def test_bad_study_files_are_refused_naming_the_culprit(changes, fragments):
    refused(study_text(**changes), *fragments)


def test_error_names_the_line_of_the_culprit():
    text = study_text(outputs={"statics": {"n_points": 3}})
    line = next(i for i, s in enumerate(text.splitlines(), 1) if '"n_points"' in s)
    refused(text, f"line {line}:", "outputs.statics.n_points")


def test_a_design_is_rechecked_by_the_parameter_parser():
    from qzs_drake.analyses.study import run_study

    study = parse_study(study_text(variables=[{"path": "stack.springs[0].thickness_mm", "values": [0.5, -0.1]}]),
                        "my.json")
    table = run_study(study).table
    assert list(table["status"]) == ["ok", "invalid"]
    err = table["error"][1]
    assert "stack.springs[0].thickness_mm" in err and "must be > 0" in err and "design 1" in err


# ------------------------------------------------------------------ paths
def test_paths_expand_get_apply():
    assert P.parse_path("stack.springs[1].cone_height_mm") == ["stack", "springs", 1, "cone_height_mm"]
    assert P.expand("stack.springs[*].thickness_mm", SEED) == ["stack.springs[0].thickness_mm",
                                                               "stack.springs[1].thickness_mm"]
    assert P.get_value(SEED, "stack.springs.count") == 2
    assert P.get_value(SEED, "stack.springs[0].free_height_mm") == pytest.approx(0.705 + 0.5)
    new = P.apply_values(SEED, {"stack.springs.count": 3, "stack.springs[2].free_height_mm": 1.3,
                                "stack.springs[2].thickness_mm": 0.45})
    assert len(new["stack"]["springs"]) == 3 and len(SEED["stack"]["springs"]) == 2
    # free height applied after the thickness, whatever the order: h0 = l0 - t
    assert new["stack"]["springs"][2]["cone_height_mm"] == pytest.approx(1.3 - 0.45)
    for bad in ("", "a..b", ".a", "a.", "a[x]", "[0]", "a[1]b"):
        with pytest.raises(InputError):
            P.parse_path(bad)


def test_paths_name_list_objects():
    """[name=...] picks the object of a list by its "name" (a qzs-model/1 document's elements, bodies)."""
    doc = read_json(resolve_parameter_file("two-mass-isolator", "qzs-model/1"))
    assert P.parse_path("elements[name=stack].springs[1].cone_height_mm") == [
        "elements", P.Named("stack"), "springs", 1, "cone_height_mm"]
    assert P.expand("elements[name=stack].springs[*].thickness_mm", doc) == [
        "elements[name=stack].springs[0].thickness_mm", "elements[name=stack].springs[1].thickness_mm"]
    assert P.get_value(doc, "bodies[name=frame].mass_kg") == 4.0
    assert P.get_value(doc, "elements[name=stack].springs.count") == 2
    new = P.apply_values(doc, {"elements[name=mount].k_n_per_mm": 90.0,
                               "elements[name=stack].springs[0].free_height_mm": 1.3})
    mount = next(e for e in new["elements"] if e["name"] == "mount")
    assert mount["k_n_per_mm"] == 90.0 and new["elements"][0]["springs"][0]["cone_height_mm"] == pytest.approx(0.8)
    assert next(e for e in doc["elements"] if e["name"] == "mount")["k_n_per_mm"] == 150.0  # a copy
    with pytest.raises(InputError, match="no object named 'spring'.*'stack'"):
        P.expand("elements[name=spring].springs[0].thickness_mm", doc)
    for bad in ("elements[name=].x", "[name=a].b", "elements[name=a b].x"):
        with pytest.raises(InputError):
            P.parse_path(bad)
    # tolerances and columns keep the name
    study = parse_study(json.dumps({"schema": "qzs-study/1", "name": "t", "model": "two-mass-isolator",
                                    "variables": [{"path": "elements[name=stack].springs[*].thickness_mm",
                                                   "tolerance": "DIN EN 16983"}],
                                    "sampling": {"method": "monte_carlo", "n": 2}, "outputs": {"statics": {}}}),
                        "my.json")
    assert [v.column for v in study.variables] == ["elements[name=stack].springs[0].thickness_mm",
                                                   "elements[name=stack].springs[1].thickness_mm"]
    assert study.variables[0].marginal.low == pytest.approx(0.44) and study.variables[0].marginal.high == 0.52


# --------------------------------------------------------------- tolerances
def test_din_en_16983_tolerances_match_the_standards_tables():
    # DIN EN 16983 / DIN 2093 clause 6: t 0.2-0.6 +0.02/-0.06; 0.6-1.25 +0.03/-0.09; 1.25-3.8 +0.04/-0.12
    assert deviation_mm("thickness_mm", 0.5, 0.5) == (0.02, -0.06)
    assert deviation_mm("thickness_mm", 0.6, 0.6) == (0.02, -0.06)
    assert deviation_mm("thickness_mm", 1.0, 1.0) == (0.03, -0.09)
    assert deviation_mm("thickness_mm", 1.25, 1.25) == (0.04, -0.12)
    assert deviation_mm("thickness_mm", 8.0, 8.0) == (0.10, -0.10)
    # l0: group 1 +0.10/-0.05, 2.0 < t <= 3.0 +0.20/-0.10
    assert deviation_mm("free_height_mm", 1.2, 0.5) == (0.10, -0.05)
    assert deviation_mm("free_height_mm", 3.5, 2.5) == (0.20, -0.10)
    # De h12, Di H12: IT12 = 0.25 mm over 30-50 mm, 0.21 mm over 18-30 mm (ISO 286-2)
    assert deviation_mm("outer_diameter_mm", 34.5, 0.5) == (0.0, -0.25)
    assert deviation_mm("inner_diameter_mm", 22.4, 0.5) == (0.21, 0.0)
    assert tolerance_band_mm("thickness_mm", 0.5, 0.5) == pytest.approx((0.44, 0.52))
    with pytest.raises(InputError):
        deviation_mm("thickness_mm", 20.0, 20.0)


# ---------------------------------------------------------------- hypothesis
VARIABLE_CHOICES = ["mass_kg", "stack.springs[0].thickness_mm", "stack.springs[1].cone_height_mm",
                    "stack.springs[*].youngs_modulus_gpa", "damping.c_n_s_per_mm"]


@st.composite
def valid_studies(draw):
    method = draw(st.sampled_from(["grid", "monte_carlo", "lhs", "sobol", "saltelli"]))
    paths = draw(st.lists(st.sampled_from(VARIABLE_CHOICES), min_size=1, max_size=3, unique=True))
    variables = []
    for p in paths:
        nominal = P.get_value(SEED, P.expand(p, SEED)[0])
        lo, hi = nominal * 0.9, nominal * 1.1
        if method == "grid":
            kind = draw(st.sampled_from(["values", "range"]))
            v = ({"values": sorted(draw(st.lists(st.floats(lo, hi), min_size=1, max_size=3)))} if kind == "values"
                 else {"range": [lo, hi], "steps": draw(st.integers(2, 3))})
        else:
            v = draw(st.sampled_from([{"range": [lo, hi]},
                                      {"distribution": {"type": "normal", "std_rel": 0.02}},
                                      {"distribution": {"type": "uniform", "low_rel": 0.95, "high_rel": 1.05}},
                                      {"distribution": {"type": "triangular", "low": lo, "high": hi}}]))
        if "[*]" in p:
            v["tied"] = draw(st.booleans())
        variables.append(dict(path=p, **v))
    sampling = {"method": method} if method == "grid" else {"method": method, "n": draw(st.integers(2, 8)),
                                                           "seed": draw(st.integers(0, 5))}
    outputs = draw(st.sampled_from([{"statics": {}}, {"statics": {"qzs_threshold_n_per_mm": 1.5}}, {"linear": {}},
                                    {"statics": {"n_points": 201}, "linear": {}}]))
    return {"schema": "qzs-study/1", "name": "h", "model": "seed-000", "variables": variables,
            "sampling": sampling, "outputs": outputs}


def _leaf_paths(obj, base=""):
    from qzs_drake.analyses.study.jsonpos import join_path

    if isinstance(obj, dict):
        for k, v in obj.items():
            yield from _leaf_paths(v, join_path(base, k))
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            yield from _leaf_paths(v, join_path(base, i))
    else:
        yield base


def _set(obj, path, value):
    tokens = P.parse_path(path)
    for t in tokens[:-1]:
        obj = obj[t]
    obj[tokens[-1]] = value


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(valid_studies())
def test_generated_valid_study_files_are_accepted(data):
    study = parse_study(json.dumps(data, indent=1), "gen.json")
    designs = study.designs()
    assert designs and all(set(d.values) == {v.column for v in study.variables} for d in designs)


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(valid_studies(), st.data())
def test_mutated_study_files_are_refused_naming_the_culprit(data, draw):
    """An unknown key added anywhere, or a value replaced by a wrong type, is refused and the
    message names the mutated key (or its parent object)."""
    mutation = draw.draw(st.sampled_from(["unknown_key", "wrong_type"]))
    if mutation == "unknown_key":
        objects = [""] + sorted({p.rsplit(".", 1)[0] for p in _leaf_paths(data) if "." in p})
        objects = [o for o in objects if isinstance(P.get_value(data, o) if o else data, dict)]
        target = draw.draw(st.sampled_from(objects))
        (P.get_value(data, target) if target else data)["zz_unknown"] = 1
        culprit = f"{target}.zz_unknown" if target else "zz_unknown"
    else:
        leaves = [p for p in _leaf_paths(data) if not p.endswith(".seed") and not p.endswith("tied")]
        target = draw.draw(st.sampled_from(leaves))
        old = P.get_value(data, target)
        _set(data, target, "oops" if not isinstance(old, str) else 12345)
        culprit = target
    text = json.dumps(data, indent=1)
    with pytest.raises(InputError) as exc:
        parse_study(text, "mut.json")
    msg = str(exc.value)
    parent = culprit.rsplit(".", 1)[0] if "." in culprit else culprit
    assert msg.startswith("mut.json: ") and (culprit in msg or parent in msg or "model" in msg), (culprit, msg)


def test_key_lines_are_recorded():
    obj, lines = loads_with_lines('{\n "a": {\n  "b": [1,\n   2]\n }\n}')
    assert obj == {"a": {"b": [1, 2]}}
    assert lines["a"] == 2 and lines["a.b"] == 3 and lines["a.b[1]"] == 4


def test_a_tied_variable_reaches_every_disk_of_a_counted_stack():
    from qzs_drake.analyses.study.runner import make_tasks

    study = parse_study(study_text(variables=[
        {"path": "stack.springs[*].cone_height_mm", "values": [0.6, 0.7], "tied": True},
        {"path": "stack.springs.count", "values": [1, 3]}]), "my.json")
    designs, keys, tasks, pre_refused = make_tasks(study)
    assert len(designs) == 4 and not pre_refused
    for d, key in zip(designs, keys):
        springs = tasks[key]["parameters"]["stack"]["springs"]
        assert len(springs) == d.values["stack.springs.count"]
        assert all(s["cone_height_mm"] == d.values["stack.springs[*].cone_height_mm"] for s in springs)
    refused_text = study_text(variables=[{"path": "stack.springs[*].cone_height_mm", "values": [0.6]},
                                         {"path": "stack.springs.count", "values": [1, 3]}])
    refused(refused_text, "variables[0].path", "must be tied")
