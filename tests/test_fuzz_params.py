"""Property-based tests of the model-file parsers (qzs-disk-stack/1, qzs-quarter-car/1 and qzs-model/1):
generated valid files are accepted with their numbers; every mutation (a dropped key, NaN,
inf, an overflowing number, a duplicate key, a wrong type, truncation, bad encoding, an
unknown key) is refused naming the file and the culprit, and the command writes nothing."""

import json
import tempfile
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fuzz_mutations import MUTATIONS, mutate
from qzs_drake.apps import sweep
from qzs_drake.params.loading import ParameterError, resolve_parameter_file
from qzs_drake.params.model_file import load_model, model_document
from qzs_drake.params.quarter_car_params import load_quarter_car_parameters

# capsys is read (and so emptied) in every example
FUZZ = settings(max_examples=40, deadline=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])


@st.composite
def disk(draw):
    De = draw(st.floats(10.0, 200.0))
    Di = De * draw(st.floats(0.2, 0.85))
    width = 0.5 * (De - Di)
    t = width * draw(st.floats(0.01, 0.3))
    h0 = min(t * draw(st.floats(0.2, 2.6)), 0.95 * width)
    return {"outer_diameter_mm": De, "inner_diameter_mm": Di, "thickness_mm": t, "cone_height_mm": h0,
            "youngs_modulus_gpa": draw(st.floats(50.0, 400.0)), "poisson_ratio": draw(st.floats(0.0, 0.49))}


@st.composite
def disk_stack_file(draw):
    return {"schema": "qzs-disk-stack/1", "name": draw(st.text("abcdefgh-0123", min_size=1, max_size=12)),
            "description": "generated", "mass_kg": draw(st.floats(1e-3, 1e4)),
            "force_form": draw(st.sampled_from(["din", "seed"])),
            "stack": {"arrangement": "series", "springs": draw(st.lists(disk(), min_size=1, max_size=3))},
            "damping": {"model": "viscous", "c_n_s_per_mm": draw(st.floats(0.0, 10.0))}}


def _write(content: bytes) -> Path:
    folder = Path(tempfile.mkdtemp(prefix="qzs-fuzz-"))
    path = folder / "params.json"
    path.write_bytes(content)
    return path


@FUZZ
@given(data=disk_stack_file(), bom=st.booleans(), shuffle=st.randoms(use_true_random=False))
def test_valid_disk_stack_files_are_accepted(data, bom, shuffle):
    keys = list(data)
    shuffle.shuffle(keys)  # key order does not matter
    text = json.dumps({k: data[k] for k in keys}, indent=1)
    path = _write((b"\xef\xbb\xbf" if bom else b"") + text.encode())
    p = load_model(path)
    assert p.mass_kg == pytest.approx(data["mass_kg"])
    assert len(p.stack.disks) == len(data["stack"]["springs"])
    d0 = data["stack"]["springs"][0]
    assert p.stack.disks[0].thickness_m == pytest.approx(d0["thickness_mm"] * 1e-3)


REQUIRED_DISK_PATHS = [("schema",), ("name",), ("mass_kg",), ("stack",), ("stack", "springs", 0, "thickness_mm"),
                       ("stack", "springs", 0, "outer_diameter_mm"), ("damping", "model")]


@FUZZ
@given(data=disk_stack_file(), kind=st.sampled_from(MUTATIONS), pick=st.data())
def test_every_mutation_of_a_disk_stack_file_is_refused_naming_the_culprit(data, kind, pick, capsys):
    content, what = mutate(data, kind, lambda n: pick.draw(st.integers(0, n - 1)), REQUIRED_DISK_PATHS)
    path = _write(content)
    with pytest.raises(ParameterError) as info:
        load_model(path)
    message = str(info.value)
    assert "params.json" in message and what in message, (kind, message)
    # the command refuses it with exit 2 and writes nothing
    out = path.parent / "out.json"
    assert sweep.main([str(path), "--json", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "params.json" in err and "Traceback" not in err
    assert sorted(p.name for p in path.parent.iterdir()) == ["params.json"]


# ------------------------------------------------------------------ quarter car
def _shipped(name):
    return json.loads(Path(resolve_parameter_file(name, "qzs-quarter-car/1")).read_text())


@st.composite
def quarter_car_file(draw):
    base = _shipped(draw(st.sampled_from(["traditional", "dmax", "paper"])))
    base["name"] = "generated"
    base["unsprung_mass_kg"] *= draw(st.floats(0.5, 2.0))
    base["tyre"]["stiffness_n_per_mm"] *= draw(st.floats(0.5, 2.0))
    base["suspension"]["damping_n_s_per_mm"] *= draw(st.floats(0.0, 2.0))
    if base["suspension"]["type"] == "linear":
        base["sprung_mass_kg"] *= draw(st.floats(0.5, 2.0))
        base["suspension"]["stiffness_n_per_mm"] *= draw(st.floats(0.5, 2.0))
    if draw(st.booleans()):
        del base["end_stops"]
    return base


@FUZZ
@given(data=quarter_car_file())
def test_valid_quarter_car_files_are_accepted(data):
    path = _write(json.dumps(data).encode())
    p = load_quarter_car_parameters(path)
    assert p.unsprung_mass_kg == pytest.approx(data["unsprung_mass_kg"])
    assert (p.end_stops is None) == ("end_stops" not in data)


REQUIRED_QC_PATHS = [("schema",), ("sprung_mass_kg",), ("tyre", "stiffness_n_per_mm"), ("motion_ratio",),
                     ("suspension", "type"), ("suspension", "damping_n_s_per_mm")]


@FUZZ
@given(data=quarter_car_file(), kind=st.sampled_from(MUTATIONS), pick=st.data())
def test_every_mutation_of_a_quarter_car_file_is_refused_naming_the_culprit(data, kind, pick):
    content, what = mutate(data, kind, lambda n: pick.draw(st.integers(0, n - 1)), REQUIRED_QC_PATHS)
    path = _write(content)
    with pytest.raises(ParameterError) as info:
        load_quarter_car_parameters(path)
    message = str(info.value)
    assert "params.json" in message and (what in message or (what == "type" and "'type'" in message)), \
        (kind, message)


# ------------------------------------------------------------------ qzs-model/1
@st.composite
def model_file(draw):
    """A shipped model's document with its numbers scaled (each element's own keys, file units)."""
    name = draw(st.sampled_from(["two-mass-isolator", "bouc-wen-isolator", "oblique-spring-isolator"]))
    doc = model_document(load_model(name))
    doc["name"] = "generated"
    for body in doc["bodies"]:
        body["mass_kg"] *= draw(st.floats(0.9, 1.1))
    for element in doc["elements"]:
        for key in ("c_n_s_per_mm", "k_n_per_mm", "yield_displacement_mm"):
            if key in element:
                element[key] *= draw(st.floats(0.5, 2.0))
    return doc


REQUIRED_MODEL_PATHS = [("schema",), ("name",), ("bodies",), ("elements",), ("bodies", 0, "mass_kg"),
                        ("elements", 0, "type"), ("elements", 0, "between"), ("elements", 1, "name")]


@FUZZ
@given(data=model_file())
def test_valid_model_files_are_accepted_and_round_trip(data):
    path = _write(json.dumps(data).encode())
    m = load_model(path)
    assert [b.mass_kg for b in m.bodies] == pytest.approx([b["mass_kg"] for b in data["bodies"]])
    # exact at the model's level: what it writes reads back to the same model and writes the same document
    # (a file value may come back in fewer digits: both are the same SI number)
    written = model_document(m)
    again = load_model(_write(json.dumps(written).encode()))
    assert again == m and model_document(again) == written


@FUZZ
@given(data=model_file(), kind=st.sampled_from(MUTATIONS), pick=st.data())
def test_every_mutation_of_a_model_file_is_refused_naming_the_culprit(data, kind, pick):
    content, what = mutate(data, kind, lambda n: pick.draw(st.integers(0, n - 1)), REQUIRED_MODEL_PATHS)
    path = _write(content)
    with pytest.raises(ParameterError) as info:
        load_model(path)
    message = str(info.value)
    assert "params.json" in message and (what in message or repr(what) in message), (kind, what, message)
