"""The shipped JSON Schemas (qzs_drake/schemas, issue 11 point 6): each is a valid Draft 2020-12
schema; every shipped parameter and study file, the real measurements' meta.json and a
calibration's report.json and model.json validate; and schema and parser agree: a mutated
document that the schema rejects is rejected by the parser, with an InputError naming the key
(and, when the schema is what caught it, the line)."""

import json
import subprocess
import sys
from pathlib import Path

import jsonschema
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from qzs_drake import schemas
from qzs_drake.errors import InputError

ROOT = Path(__file__).resolve().parents[1]
DATA = Path(__file__).resolve().parent / "data"
SHIPPED = sorted((ROOT / "qzs_drake" / "params").glob("*.json")) + sorted((ROOT / "qzs_drake" / "studies").glob("*.json"))
REAL_METAS = sorted((DATA / "real").glob("*/meta.json"))

AGREE = settings(max_examples=60, deadline=None,
                 suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])


def _format(doc):
    return doc.get("schema") or doc.get("format")


@pytest.mark.parametrize("name", sorted(schemas.FORMATS))
def test_each_schema_is_a_valid_draft_2020_12_schema_named_after_its_format(name):
    doc = schemas.schema(name)
    jsonschema.Draft202012Validator.check_schema(doc)
    assert doc["$schema"] == "https://json-schema.org/draft/2020-12/schema"
    assert doc["$id"] == f"urn:qzs-drake:schema:{name}"
    assert doc["properties"].get("schema", doc["properties"].get("format")) == {"const": name}


def test_the_schemas_are_package_data():
    """pyproject.toml ships them (an installed package has them, not only this checkout)."""
    text = (ROOT / "pyproject.toml").read_text()
    assert '"qzs_drake.schemas" = ["*.schema.json"]' in text
    assert '"jsonschema' in text.split("[project.scripts]")[0]
    on_disk = {p.name for p in (ROOT / "qzs_drake" / "schemas").glob("*.schema.json")}
    assert on_disk == set(schemas.FORMATS.values()) | {schemas.COMMON}


@pytest.mark.parametrize("path", SHIPPED + REAL_METAS, ids=lambda p: f"{p.parent.name}/{p.name}")
def test_shipped_and_real_files_validate(path):
    doc = json.loads(path.read_text(encoding="utf-8-sig"))
    assert schemas.problems(doc, _format(doc)) == []


def test_every_shipped_format_has_files_here():
    formats = {_format(json.loads(p.read_text(encoding="utf-8-sig"))) for p in SHIPPED + REAL_METAS}
    assert formats == {"qzs-disk-stack/1", "qzs-quarter-car/1", "qzs-study/1", "qzs-measurement/1", "qzs-model/1",
                       "qzs-wishbone/1"}


@pytest.fixture(scope="module")
def calibration_out(tmp_path_factory):
    """A real calibration's OUT_DIR: the static-only friction damper (REAL data; a few seconds)."""
    out = tmp_path_factory.mktemp("cal") / "out"
    proc = subprocess.run([sys.executable, "-m", "qzs_drake.calibrate", str(DATA / "real" / "friction_damper_static"),
                           "--out", str(out), "--quiet", "--no-plots"], capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    return out


@pytest.mark.parametrize("file, fmt", [("report.json", "qzs-calibration-report/1"),
                                       ("model.json", "qzs-model/1")])
def test_a_calibrations_report_and_model_validate(calibration_out, file, fmt):
    doc = json.loads((calibration_out / file).read_text())
    assert _format(doc) == fmt
    assert schemas.problems(doc, fmt) == []


def _model_document_with_every_effect():
    """A calibration's model.json (qzs-model/1) with every element and sensor term the loop adds."""
    from calibration_models import isolator_model
    from qzs_drake.params.model_file import load_model, model_document

    stack = load_model("seed-000").stack
    model = isolator_model(1.3, stack=stack, c_n_s_per_m=6.0, mu=0.01, edge_friction=0.02, c2_n_s2_per_m2=40.0,
                           delay_s=1.5e-3, c_abs_n_s_per_m=2.0, friction_abs_n=0.03, c2_abs_n_s2_per_m2=5.0,
                           sensor_gain=1.08, velocity_scale_m_s=5e-4).with_(name="every-effect")
    return model_document(model, provenance={"static_model": {"w": 0.02}, "calibration": {"measurement": "x"}})


def _calibrated_model_document_of_the_older_format():
    """A model.json of the older format qzs-calibrated-model/1 (which load_model still reads) with
    every effect it could hold."""
    disk = {"outer_diameter_mm": 34.5, "inner_diameter_mm": 22.4, "thickness_mm": 0.5, "cone_height_mm": 0.65,
            "youngs_modulus_gpa": 200.0, "poisson_ratio": 0.3}
    return {"schema": "qzs-calibrated-model/1", "name": "every-effect", "description": "older format",
            "mass_kg": 1.3, "gravity_m_s2": 9.81, "force_form": "din",
            "stack": {"arrangement": "series", "springs": [disk, dict(disk)]},
            "damping": {"model": "viscous+coulomb", "c_n_s_per_mm": 0.006, "mu": 0.01, "velocity_scale_mm_s": 0.5},
            "effects": {"spring_edge_friction": {"w": 0.02}, "quadratic_damping": {"c2_n_s2_per_m2": 40.0},
                        "absolute": {"c_n_s_per_mm": 0.002, "friction_force_n": 0.03, "c2_n_s2_per_m2": 5.0},
                        "sensor_delay": {"delay_ms": 1.5}, "sensor_gain": {"gain": 1.08}},
            "static_model": {"w": 0.02}, "calibration": {"measurement": "x"}}


def test_a_model_document_with_every_effect_validates():
    doc = _model_document_with_every_effect()
    assert {e["name"] for e in doc["elements"]} == {"stack", "damper", "friction", "edge_friction", "quadratic_damping",
                                                    "ground_damper", "ground_friction", "ground_quadratic_damping"}
    assert {t["type"] for s in doc["sensors"] for t in s.get("terms", [])} == {"sensor_delay", "sensor_gain"}
    assert schemas.problems(doc, "qzs-model/1") == []
    old = _calibrated_model_document_of_the_older_format()
    assert set(old["effects"]) == {"spring_edge_friction", "quadratic_damping", "absolute", "sensor_delay",
                                   "sensor_gain"}
    assert schemas.problems(old, "qzs-calibrated-model/1") == []


# ------------------------------------------------------------- messages
@pytest.mark.parametrize("doc, keypath, words", [
    ({"schema": "qzs-quarter-car/1"}, (), ["missing required key 'name'"]),
    ({"schema": "qzs-disk-stack/1", "name": "x", "mass_kg": 1.0, "stack": {"springs": [{"thickness_mm": "1"}]}},
     ("stack", "springs", 0), ["missing required key"]),
    ({"schema": "qzs-disk-stack/1", "name": "x", "mass_kg": 1.0, "stack": {"springs": []}, "mas_kg": 2},
     ("mas_kg",), ["unknown key 'mas_kg'", "mass_kg"]),
    ({"schema": "qzs-disk-stack/1", "name": "x", "mass_kg": True, "stack": {"springs": []}},
     ("mass_kg",), ["expected a number, got True"]),
])
def test_problems_name_the_key(doc, keypath, words):
    problem = schemas.first_problem(doc, _format(doc))
    assert problem.keypath == keypath
    for w in words:
        assert w in problem.message


# ------------------------------------------------- schema-only refusals in the parsers
def _seed000():
    return json.loads((ROOT / "qzs_drake" / "params" / "seed-000.json").read_text())


def test_a_departure_only_the_schema_catches_names_file_line_and_key(tmp_path):
    """meta.json's description must be text (the reader would take str() of anything): the
    schema refuses it, naming meta.json, the line of the key and the key."""
    from qzs_drake.analyses.calibration.measurement import read_measurement
    from test_calibration_measurement import write_small

    folder = write_small(tmp_path / "m")
    meta = json.loads((folder / "meta.json").read_text())
    meta["description"] = 5
    text = json.dumps(meta, indent=1)
    (folder / "meta.json").write_text(text)
    line = next(i + 1 for i, s in enumerate(text.splitlines()) if '"description"' in s)
    with pytest.raises(InputError, match=rf"meta\.json: line {line}: description: expected text, got 5 "
                                         r"\(schema qzs-measurement/1\)"):
        read_measurement(folder)


def test_model_json_with_a_wrong_type_is_refused_before_it_is_used(tmp_path):
    """The older calibrated-model reader converts with float(); the schema refuses a text first.
    A qzs-model/1 model.json: its own parser refuses it, naming the key."""
    from qzs_drake.params.model_file import load_model

    doc = _calibrated_model_document_of_the_older_format()
    doc["effects"]["sensor_gain"]["gain"] = "1.08"
    text = json.dumps(doc, indent=1)
    path = tmp_path / "model.json"
    path.write_text(text)
    line = next(i + 1 for i, s in enumerate(text.splitlines()) if '"gain"' in s)
    with pytest.raises(InputError, match=rf"model\.json: line {line}: effects\.sensor_gain\.gain: expected a number"):
        load_model(path)
    doc = _model_document_with_every_effect()
    term = next(t for s in doc["sensors"] for t in s.get("terms", []) if t["type"] == "sensor_gain")
    term["gain"] = "1.08"
    path.write_text(json.dumps(doc, indent=1))
    with pytest.raises(InputError, match=r"gain.*'1\.08'"):
        load_model(path)


# ------------------------------------------------------- schema and parser agree
def _paths(obj, path=()):
    """Every key path into dicts and lists (not the root)."""
    out = []
    if isinstance(obj, dict):
        for k, v in obj.items():
            out.append(path + (k,))
            out += _paths(v, path + (k,))
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            out.append(path + (i,))
            out += _paths(v, path + (i,))
    return out


def _get(obj, path):
    for k in path:
        obj = obj[k]
    return obj


REPLACEMENTS = ("x", "", -1.0, 0.0, 1e9, 2.5, True, None, [], {}, [1.0, "a"], {"k": 1})
UNKNOWN = "zz_not_a_key"


@st.composite
def mutation(draw, doc):
    """(mutated copy of ``doc``, the keys of which the refusal must name one): the key itself,
    or for a dropped key also the object that misses it."""
    doc = json.loads(json.dumps(doc))
    paths = _paths(doc)
    path = draw(st.sampled_from(paths))
    kind = draw(st.sampled_from(["delete", "replace", "unknown"]))
    parent = _get(doc, path[:-1])
    keys = [str(k) for k in path if isinstance(k, str)]
    named = (keys[-1],)
    if kind == "delete" and isinstance(parent, dict):
        del parent[path[-1]]
        named = tuple(keys[-2:]) if len(keys) > 1 else (keys[-1], "top level")
    elif kind == "unknown" and isinstance(_get(doc, path), dict):
        _get(doc, path)[UNKNOWN] = 1.0
        named = (UNKNOWN,)
    else:
        parent[path[-1]] = draw(st.sampled_from(REPLACEMENTS))
    return doc, named


def _disk_stack(doc, tmp):
    from qzs_drake.params.model_file import load_model

    path = tmp / "params.json"
    path.write_text(json.dumps(doc, indent=1))
    return load_model(path)


def _quarter_car(doc, tmp):
    from qzs_drake.params.quarter_car_params import load_quarter_car_parameters

    path = tmp / "params.json"
    path.write_text(json.dumps(doc, indent=1))
    return load_quarter_car_parameters(path)


def _calibrated(doc, tmp):
    from qzs_drake.params.model_file import load_model

    path = tmp / "model.json"
    path.write_text(json.dumps(doc, indent=1))
    return load_model(path)


def _study(doc, tmp):
    from qzs_drake.analyses.study.spec import parse_study

    return parse_study(json.dumps(doc, indent=1), str(tmp / "study.json"), base_dir=str(tmp))


def _measurement(doc, tmp):
    from qzs_drake.analyses.calibration.measurement import read_measurement
    from test_calibration_measurement import write_small

    folder = tmp / "meas"
    if not folder.exists():
        write_small(folder, static=True)
    (folder / "meta.json").write_text(json.dumps(doc, indent=1))
    return read_measurement(folder)


def _small_meta(tmp_path_factory, spring):
    from test_calibration_measurement import write_small

    folder = write_small(tmp_path_factory.mktemp("m") / "meas", static=True, spring=spring)
    return json.loads((folder / "meta.json").read_text())


def _shipped(name):
    return json.loads((ROOT / "qzs_drake" / name).read_text())


CASES = {
    "disk-stack seed-000": (lambda f: _shipped("params/seed-000.json"), _disk_stack),
    "quarter-car traditional": (lambda f: _shipped("params/traditional.json"), _quarter_car),
    "quarter-car dmax": (lambda f: _shipped("params/dmax.json"), _quarter_car),
    "study dmax-damping-kh": (lambda f: _shipped("studies/dmax-damping-kh.json"), _study),
    "study seed-000-tolerance": (lambda f: _shipped("studies/seed-000-tolerance.json"), _study),
    "study two-mass-mount-stiffness": (lambda f: _shipped("studies/two-mass-mount-stiffness.json"), _study),
    "calibrated model": (lambda f: _calibrated_model_document_of_the_older_format(), _calibrated),
    "model two-mass-isolator": (lambda f: _shipped("params/two-mass-isolator.json"), _calibrated),
    "model oblique-spring-isolator": (lambda f: _shipped("params/oblique-spring-isolator.json"), _calibrated),
    "model bouc-wen-isolator": (lambda f: _shipped("params/bouc-wen-isolator.json"), _calibrated),
    "measurement, disk stack": (lambda f: _small_meta(f, "stack"), _measurement),
    "measurement, linear spring": (lambda f: _small_meta(f, "linear"), _measurement),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_schema_and_parser_agree(case, tmp_path_factory):
    """A mutation (a key dropped, a value replaced by another type or out of range, an unknown
    key added) that the schema rejects is rejected by the parser with an InputError naming the
    key; one that the schema accepts is never a crash (accepted, or an InputError)."""
    make, parse = CASES[case]
    base = make(tmp_path_factory)
    fmt = _format(base)
    assert schemas.problems(base, fmt) == []
    tmp = tmp_path_factory.mktemp("agree")
    parse(base, tmp)  # the unmutated document is accepted

    @AGREE
    @given(m=mutation(base))
    def check(m):
        doc, named = m
        rejected = schemas.first_problem(doc, fmt) is not None
        try:
            parse(doc, tmp)
        except InputError as exc:
            if rejected:
                message = str(exc)
                assert any(k in message for k in named), (named, message)
                if "(schema " in message:
                    assert "line " in message, message
            return
        assert not rejected, f"the parser accepted what the schema rejects: {schemas.first_problem(doc, fmt)}"

    check()
