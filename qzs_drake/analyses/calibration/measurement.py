"""Reading and validating a ``qzs-measurement/1`` folder (../shared/spec/measurement-format.md).

A measurement is a folder with ``meta.json``, one CSV per run and optionally ``static.csv``.
Everything is checked before anything is computed or written; every refusal is a
:class:`MeasurementError` whose message names the file, the line and/or column (or, in
``meta.json``, the line and the key path) and what is wrong.

Units: files carry the contract's units (mm, m/s^2, N s/mm, N/mm); the objects returned
here are SI (m, m/s^2, N s/m, N/m) and say so in their field names.

Read more than the contract (allowed by it): ``stack.force_form`` ("din", default, or
"seed"; see qzs_drake.physics.coned_disk) and an optional ``direction`` column in
``static.csv`` (``loading``/``unloading``).  Unknown top-level keys of ``meta.json`` are
kept as warnings, not refused, so that extra bookkeeping does not stop a calibration.

The declared model (``Measurement.model``) is a :class:`~qzs_drake.params.model.RigModel`
(:func:`declared_model`): the isolator (:func:`qzs_drake.params.model.isolator`: body
``mass``, excitation node ``base``, sensors ``base_accelerometer`` / ``mass_accelerometer``,
reading displacements for displacement records) with the elements ``stack`` (a
``disk_stack``, :func:`~qzs_drake.params.disk_stack_params.parse_stack_element`) or
``spring`` (a ``linear_spring``), and the declared damping ``damper`` (viscous) and
``friction`` (coulomb, F_c = mu m g;
:func:`~qzs_drake.params.disk_stack_params.parse_damping_elements`).
"""

from __future__ import annotations

from qzs_drake.errors import InputError

import json
import math
import re
from dataclasses import dataclass, field
from pathlib import Path, PurePosixPath

import numpy as np

from qzs_drake.analyses.calibration import data_quality as dq
from qzs_drake.elements.registry import make_element
from qzs_drake.params.disk_stack_params import ISOLATOR_BETWEEN, parse_damping_elements, parse_stack_element
from qzs_drake.params.loading import JsonContentError, ParameterError, json_value_positions, loads_strict
from qzs_drake.params.model import ISOLATOR_SENSORS, Sensor, isolator
from qzs_drake.physics.coned_disk import FORCE_FORMS
from qzs_drake.schemas import first_problem

FORMAT = "qzs-measurement/1"
ACC_COLUMNS = ("base_acc_m_s2", "mass_acc_m_s2")
DISP_COLUMNS = ("base_disp_mm", "mass_disp_mm")
STATIC_COLUMNS = ("deflection_mm", "force_n")
KNOWN_META_KEYS = ("format", "description", "sample_rate_hz", "mass_kg", "gravity_m_s2", "stack",
                   "spring", "declared_damping", "runs", "static_test")
# Physical range of each column (absolute value, file units).  Far outside means wrong
# units (mm/s^2 for m/s^2, um for mm, kN for N) or a broken channel.
COLUMN_LIMITS = {"time_s": 1e7, "base_acc_m_s2": 1000.0, "mass_acc_m_s2": 1000.0,
                 "base_disp_mm": 1000.0, "mass_disp_mm": 1000.0,
                 "deflection_mm": 500.0, "force_n": 1e6}
MIN_SAMPLES = 16


class MeasurementError(InputError):
    """Bad measured data.  ``path``, ``line`` (1-based) and ``column`` locate the culprit."""

    def __init__(self, path, message, line=None, column=None):
        self.path = str(path)
        self.line = line
        self.column = column
        where = self.path
        if line is not None:
            where += f": line {line}"
        if column is not None:
            where += f", column {column}" if line is not None else f": column {column}"
        super().__init__(f"{where}: {message}")


# --------------------------------------------------------------------- records
@dataclass(frozen=True)
class Run:
    """One run file.  Signals are SI; ``quantity`` says which pair the errors are stated on.

    ``quantity == "acceleration"``: ``base``/``mass`` are the accelerations (m/s^2);
    ``"displacement"``: the displacements (m, with the file's constant offsets).
    A file with both pairs states errors on acceleration (contract); the displacements
    are then kept in ``base_disp_m``/``mass_disp_m`` but not used.
    """

    file: str
    frequency_hz: float
    amplitude_mm_pk_pk: float | None
    time_s: np.ndarray
    quantity: str
    base: np.ndarray
    mass: np.ndarray
    base_disp_m: np.ndarray | None = None
    mass_disp_m: np.ndarray | None = None
    data_quality: tuple = ()  # data_quality.Finding s on this file's channels (clipping)

    @property
    def output_column(self) -> str:
        """Column of the prediction file: ``mass_acc_m_s2`` or ``mass_disp_mm``."""
        return "mass_acc_m_s2" if self.quantity == "acceleration" else "mass_disp_mm"

    @property
    def output_scale(self) -> float:
        """File units per SI unit of the predicted column (1 for m/s^2, 1000 for mm)."""
        return 1.0 if self.quantity == "acceleration" else 1e3

    @property
    def duration_s(self) -> float:
        return float(self.time_s[-1] - self.time_s[0]) * self.time_s.size / (self.time_s.size - 1)


@dataclass(frozen=True)
class StaticTest:
    """Quasi-static force-deflection test: deflection (m) from the rig's zero, force (N).

    ``loading`` is True for the points of the loading branch (up to the first sample of
    largest deflection), False for unloading; taken from a ``direction`` column when the
    file has one.
    """

    file: str
    deflection_m: np.ndarray
    force_n: np.ndarray
    loading: np.ndarray
    note: str = ""
    direction: np.ndarray | None = None  # +1 compressing, -1 releasing, per point (see motion_direction)
    time_s: np.ndarray | None = None  # the optional time_s column
    velocity_m_s: np.ndarray | None = None  # the optional velocity_mm_s column, in m/s
    data_quality: tuple = ()  # data_quality.Finding s on this file (clipping, spread, directions)

    def __post_init__(self):
        if self.direction is None:
            object.__setattr__(self, "direction", np.where(np.asarray(self.loading, dtype=bool), 1.0, -1.0))

    @property
    def both_directions(self) -> bool:
        """True when the test holds both directions of motion (at least 5 % of the points
        each): only then can a force that reverses with the motion (friction) be told from
        the rig's zero."""
        up = float(np.mean(self.direction > 0))
        return 0.05 <= up <= 0.95


DEFAULT_VELOCITY_SCALE_M_S = 1e-3  # declared_damping.velocity_scale_mm_s when absent (1 mm/s)


@dataclass(frozen=True)
class Measurement:
    """A validated measurement folder.  What meta.json *declares* is ``model`` (the nominal
    RigModel, :func:`declared_model`), with ``damping_model`` (declared_damping.model:
    "none", "viscous", "coulomb", "viscous+coulomb") and ``velocity_scale_m_s`` (its smoothed
    sgn's scale, shared by every friction law the loop adds).  ``runs`` in meta.json order.
    """

    root: Path
    name: str
    description: str
    sample_rate_hz: float
    mass_kg: float
    gravity_m_s2: float
    model: object  # the declared RigModel
    runs: tuple
    damping_model: str = "none"
    velocity_scale_m_s: float = DEFAULT_VELOCITY_SCALE_M_S
    force_form: str = "din"
    static_test: StaticTest | None = None
    warnings: tuple = ()  # every warning's text, the data-quality findings' among them
    meta: dict = field(default_factory=dict, repr=False)
    data_quality: tuple = ()  # data_quality.Finding s of every file (data_quality module), in reading order

    @property
    def rig(self) -> str:
        return "disk_stack" if self.stack is not None else "linear_spring"

    @property
    def stack(self):
        """The declared ``DiskStack`` (top first), or None for a linear-spring rig."""
        stacks = self.model.elements_of_type("disk_stack")
        return stacks[0].stack if stacks else None

    @property
    def linear_stiffness_n_per_m(self) -> float | None:
        """The declared linear spring's k (N/m), or None for a disk-stack rig."""
        springs = self.model.elements_of_type("linear_spring")
        return springs[0].value("stiffness_n_per_m") if springs else None


def declared_model(name: str, mass_kg: float, gravity_m_s2: float, spring_element, damping_elements,
                   quantity: str = "acceleration", description: str = ""):
    """The declared isolator: body ``mass`` on ``spring_element`` (``stack`` or ``spring``) and the
    declared damping, excited at ``base``; its sensors read ``quantity`` (the records')."""
    sensors = ISOLATOR_SENSORS if quantity == "acceleration" else tuple(
        Sensor(s.name, s.node, "displacement") for s in ISOLATOR_SENSORS)
    return isolator(name, mass_kg, [spring_element] + list(damping_elements), gravity_m_s2, description,
                    sensors=sensors)


class _Meta:
    """meta.json with line lookup for error messages."""

    def __init__(self, path: Path):
        self.path = path
        try:
            self.text = path.read_text(encoding="utf-8-sig")  # a byte-order mark is allowed
        except FileNotFoundError:
            raise MeasurementError(path, "no meta.json in the measurement folder") from None
        except (OSError, UnicodeDecodeError) as exc:
            raise MeasurementError(path, f"cannot be read as UTF-8 text: {exc}") from None
        try:
            self.data = loads_strict(self.text)  # duplicate keys and NaN / Infinity refused
        except json.JSONDecodeError as exc:
            raise MeasurementError(path, f"invalid JSON: {exc.msg}", line=exc.lineno,
                                   column=exc.colno) from None
        except JsonContentError as exc:
            raise MeasurementError(path, f"{exc.key_name}: {exc.problem}", line=exc.line) from None
        if not isinstance(self.data, dict):
            raise MeasurementError(path, f"top level must be a JSON object, got {type(self.data).__name__}", line=1)
        self.positions = json_value_positions(self.text)

    def line(self, keypath) -> int | None:
        keypath = tuple(keypath)
        while keypath not in self.positions and keypath:
            keypath = keypath[:-1]
        pos = self.positions.get(keypath)
        return None if pos is None else self.text.count("\n", 0, pos) + 1

    def error(self, keypath, message):
        name = _keypath_name(keypath)
        return MeasurementError(self.path, f"{name}: {message}" if name else message, line=self.line(keypath))

    def number(self, obj, keypath, key, low, high, default=None, low_inclusive=False):
        if key not in obj:
            if default is not None:
                return float(default)
            raise self.error(keypath, f"missing required key {key!r}")
        value = obj[key]
        path = tuple(keypath) + (key,)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.error(path, f"expected a number, got {value!r}")
        value = float(value)
        if not math.isfinite(value):
            raise self.error(path, f"must be finite, got {value!r}")
        if (value < low if low_inclusive else value <= low) or value > high:
            lo = "[" if low_inclusive else "("
            raise self.error(path, f"{value!r} is out of physical range {lo}{low:g}, {high:g}]")
        return value


def _keypath_name(keypath) -> str:
    out = ""
    for k in keypath:
        out += f"[{k}]" if isinstance(k, int) else (f".{k}" if out else str(k))
    return out


# ------------------------------------------------------------------ reading
def read_measurement(folder) -> Measurement:
    """Read and validate a qzs-measurement/1 folder; raise MeasurementError if anything is wrong."""
    root = Path(folder)
    if not root.is_dir():
        raise MeasurementError(root, "not a folder (a measurement is a folder holding meta.json)")
    meta = _Meta(root / "meta.json")
    d = meta.data
    warnings = _check_extra_keys(meta, d, (), KNOWN_META_KEYS, closed=False)  # a near-miss is refused
    if "format" not in d:
        raise meta.error((), f"missing required key 'format' (must be {FORMAT!r})")
    if d["format"] != FORMAT:
        raise meta.error(("format",), f"must be {FORMAT!r}, got {d['format']!r}")
    fs = meta.number(d, (), "sample_rate_hz", 0.0, 1e6)
    mass_kg = meta.number(d, (), "mass_kg", 0.0, 1e4)
    gravity = meta.number(d, (), "gravity_m_s2", 0.0, 100.0, default=9.81)

    force_form = "din"
    if ("stack" in d) == ("spring" in d):
        raise meta.error((), "give exactly one of 'stack' (coned disks) or 'spring' (linear spring)")
    if "stack" in d:
        spring, force_form = _read_stack(meta, d["stack"])
    else:
        spring = make_element("linear_spring", "spring", ISOLATOR_BETWEEN,
                              stiffness_n_per_m=_read_linear_spring(meta, d["spring"]))

    damping_model, vs = "none", DEFAULT_VELOCITY_SCALE_M_S
    damping = []
    if "declared_damping" in d:
        obj = d["declared_damping"]
        try:
            damping = parse_damping_elements(obj, "declared_damping", mass_kg, gravity)
        except ParameterError as exc:
            raise MeasurementError(meta.path, str(exc), line=meta.line(("declared_damping",))) from None
        damping_model = obj["model"]
        vs = float(obj.get("velocity_scale_mm_s", DEFAULT_VELOCITY_SCALE_M_S * 1e3)) * 1e-3
    else:
        warnings.append("meta.json: no declared_damping; the declared model has no damping")

    runs_meta = d.get("runs")
    if not isinstance(runs_meta, list):
        raise meta.error(("runs",) if "runs" in d else (), "'runs' must be a list of run objects")
    static_meta = d.get("static_test")
    if not runs_meta and static_meta is None:
        raise meta.error(("runs",), "no runs and no static_test: nothing to calibrate")
    seen = {}
    runs = []
    findings = []  # data_quality.Finding s: what the format allows but is suspicious
    for i, r in enumerate(runs_meta):
        run_file, freq, amp, extra = _read_run_entry(meta, r, i, fs)
        _check_run_name(meta, run_file, i, seen)
        warnings += extra
        path = root / run_file
        if not path.is_file():
            raise MeasurementError(path, f"run file named in meta.json (runs[{i}].file, line "
                                   f"{meta.line(('runs', i, 'file'))}) does not exist")
        run = read_run_file(path, run_file, freq, amp, fs)
        runs.append(run)
        findings += list(run.data_quality) + dq.run_findings(
            run, _declared_where(meta, ("runs", i, "excitation", "frequency_hz")),
            _declared_where(meta, ("runs", i, "excitation", "amplitude_mm_pk_pk")))

    static = None
    if static_meta is not None:
        static = _read_static_entry(meta, root, static_meta)
        findings += list(static.data_quality)
    _check_schema(meta)
    quantity = runs[0].quantity if runs else "acceleration"
    model = declared_model(f"declared-{root.resolve().name}", mass_kg, gravity, spring, damping, quantity,
                           "the model meta.json declares")
    findings += dq.roles_findings(runs, model)
    warnings += [f.text() for f in findings]
    return Measurement(root=root, name=root.resolve().name, description=str(d.get("description", "")),
                       sample_rate_hz=fs, mass_kg=mass_kg, gravity_m_s2=gravity, model=model, runs=tuple(runs),
                       damping_model=damping_model, velocity_scale_m_s=vs, force_form=force_form,
                       static_test=static, warnings=tuple(warnings), meta=d, data_quality=tuple(findings))


def _declared_where(meta: _Meta, keypath) -> str:
    """"runs[0].excitation.frequency_hz, meta.json line 18": where meta.json declares a value."""
    line = meta.line(keypath)
    return f"{_keypath_name(keypath)}, meta.json line {line}" if line is not None else _keypath_name(keypath)


def _check_schema(meta: _Meta) -> None:
    """meta.json against the shipped JSON Schema (qzs_drake/schemas/measurement.schema.json),
    after the checks above, whose messages come first; a departure they missed is refused
    naming the line and the key path."""
    problem = first_problem(meta.data, FORMAT)
    if problem is not None:
        raise meta.error(problem.keypath, f"{problem.message} (schema {FORMAT})")


def _read_stack(meta: _Meta, obj):
    if not isinstance(obj, dict):
        raise meta.error(("stack",), "expected an object with 'springs'")
    unknown = sorted(set(obj) - {"arrangement", "springs", "force_form"})
    if unknown:
        raise meta.error(("stack",), f"unknown key(s) {unknown}; allowed: arrangement, springs, force_form")
    if obj.get("arrangement", "series") != "series":
        raise meta.error(("stack", "arrangement"), f"only 'series' is supported, got {obj['arrangement']!r}")
    force_form = obj.get("force_form", "din")
    if force_form not in FORCE_FORMS:
        raise meta.error(("stack", "force_form"), f"must be one of {FORCE_FORMS}, got {force_form!r}")
    springs = obj.get("springs")
    if not isinstance(springs, list) or not springs:
        raise meta.error(("stack", "springs") if "springs" in obj else ("stack",),
                         "expected a non-empty list of disks, top (mass side) first")
    for i, s in enumerate(springs):
        if not isinstance(s, dict):
            raise meta.error(("stack", "springs", i), f"expected a disk object, got {s!r}")
    try:
        element = parse_stack_element({k: v for k, v in obj.items() if k != "force_form"}, "stack", force_form)
    except (ParameterError, ValueError) as exc:
        found = re.search(r"springs\[(\d+)\]", str(exc))
        keypath = ("stack", "springs", int(found.group(1))) if found else ("stack",)
        raise MeasurementError(meta.path, str(exc), line=meta.line(keypath)) from None
    return element, force_form


def _read_linear_spring(meta: _Meta, obj):
    if not isinstance(obj, dict):
        raise meta.error(("spring",), "expected {'model': 'linear', 'k_n_per_mm': ...}")
    unknown = sorted(set(obj) - {"model", "k_n_per_mm"})
    if unknown:
        raise meta.error(("spring",), f"unknown key(s) {unknown}; allowed: model, k_n_per_mm")
    if obj.get("model") != "linear":
        raise meta.error(("spring", "model"), f"only 'linear' is supported, got {obj.get('model')!r}")
    return 1e3 * meta.number(obj, ("spring",), "k_n_per_mm", 0.0, 1e6)


def _safe_relative(meta: _Meta, keypath, name):
    if not isinstance(name, str) or not name.strip():
        raise meta.error(keypath, f"expected a file name, got {name!r}")
    p = PurePosixPath(name.replace("\\", "/"))
    if p.is_absolute() or ".." in p.parts or p.name in ("", "meta.json", "report.json"):
        raise meta.error(keypath, f"{name!r} must be a file name inside the measurement folder")
    return str(p)


# Names the calibration writes into OUT_DIR (report.py): a run may not be named like one, nor
# sit under before/ (where the declared model's predictions go).
RESERVED_OUTPUT_NAMES = ("report.json", "model.json", "static.csv", "meta.json", ".qzs-output.json",
                         "transmissibility.png", "residual_signatures.png", "restoring_force_surface.png",
                         "waveforms.png", "static.png")
RUN_KEYS = ("file", "excitation")
EXCITATION_KEYS = ("kind", "frequency_hz", "amplitude_mm_pk_pk")
STATIC_TEST_KEYS = ("file", "note")


def _normalised_key(key: str) -> str:
    return re.sub(r"[^a-z0-9]", "", key.lower())


def near_miss(key: str, known) -> str | None:
    """The known key that ``key`` is probably a misspelling of (same letters and digits once
    case and separators are dropped, the same letters swapped, or difflib ratio >= 0.8),
    else None."""
    import difflib

    if key in known:
        return None
    for k in known:  # same letters once case and separators go, or letters swapped
        a, b = _normalised_key(k), _normalised_key(key)
        if a == b or (len(a) >= 3 and sorted(a) == sorted(b)):
            return k
    close = difflib.get_close_matches(key, list(known), n=1, cutoff=0.8)
    return close[0] if close else None


def _check_extra_keys(meta: _Meta, obj: dict, keypath, known, closed: bool) -> list:
    """Refuse a near-miss of a known key ("did you mean"); in a ``closed`` object refuse every
    unknown key; otherwise keep the extra keys (free bookkeeping such as ``source_file``)
    and return warnings naming them."""
    extra = []
    for key in obj:
        if key in known:
            continue
        guess = near_miss(key, known)
        if guess is not None:
            raise meta.error(tuple(keypath) + (key,), f"unknown key {key!r}: did you mean {guess!r}?")
        if closed:
            raise meta.error(tuple(keypath) + (key,), f"unknown key {key!r}; allowed keys are {list(known)}")
        extra.append(key)
    return [f"meta.json line {meta.line(tuple(keypath) + (k,))}: {_keypath_name(tuple(keypath) + (k,))}: "
            f"extra key kept, not used" for k in extra]


def _check_run_name(meta: _Meta, run_file: str, i: int, seen: dict) -> None:
    """Refuse run names that collide once normalised (case, ``./``, a file and a folder of the
    same name) or with a file the calibration writes (report.json, the plots, before/...)."""
    parts = PurePosixPath(run_file).parts
    norm = tuple(p.lower() for p in parts)
    where = ("runs", i, "file")
    if norm[0] == "before":
        raise meta.error(where, f"{run_file!r}: a run may not sit in a folder named 'before' (the calibration "
                         f"writes the declared model's predictions to OUT_DIR/before/)")
    if len(norm) == 1 and norm[0] in RESERVED_OUTPUT_NAMES:
        raise meta.error(where, f"{run_file!r}: the calibration writes a file of this name into OUT_DIR; "
                         f"rename the run (reserved: {', '.join(RESERVED_OUTPUT_NAMES)})")
    for other_norm, (j, other) in seen.items():
        if other_norm == norm:
            how = "is listed twice" if other == run_file else f"is the same file as {other!r} once normalised"
            raise meta.error(where, f"{run_file!r} {how} (runs[{j}])")
        shorter = min(len(norm), len(other_norm))
        if norm[:shorter] == other_norm[:shorter]:
            raise meta.error(where, f"{run_file!r} and {other!r} (runs[{j}]) would be a file and a folder of "
                             f"the same name in OUT_DIR")
    seen[norm] = (i, run_file)


def _read_run_entry(meta: _Meta, r, i, fs):
    where = ("runs", i)
    if not isinstance(r, dict):
        raise meta.error(where, "expected an object with 'file' and 'excitation'")
    for key in ("file", "excitation"):
        if key not in r:
            raise meta.error(where, f"missing required key {key!r}")
    extra = _check_extra_keys(meta, r, where, RUN_KEYS, closed=False)
    run_file = _safe_relative(meta, where + ("file",), r["file"])
    ex = r["excitation"]
    if not isinstance(ex, dict):
        raise meta.error(where + ("excitation",), "expected an object with kind, frequency_hz, amplitude_mm_pk_pk")
    _check_extra_keys(meta, ex, where + ("excitation",), EXCITATION_KEYS, closed=True)
    if ex.get("kind", "sine") != "sine":
        raise meta.error(where + ("excitation", "kind"), f"only 'sine' excitation is supported, got {ex.get('kind')!r}")
    freq = meta.number(ex, where + ("excitation",), "frequency_hz", 0.0, 0.5 * fs)
    if freq >= 0.5 * fs:
        raise meta.error(where + ("excitation", "frequency_hz"),
                         f"{freq:g} Hz is at or above the Nyquist frequency {0.5 * fs:g} Hz")
    amp = None
    if "amplitude_mm_pk_pk" in ex:
        amp = meta.number(ex, where + ("excitation",), "amplitude_mm_pk_pk", 0.0, 1000.0)
    return run_file, freq, amp, extra


def _read_static_entry(meta: _Meta, root: Path, obj):
    where = ("static_test",)
    if not isinstance(obj, dict) or "file" not in obj:
        raise meta.error(where, "expected an object with 'file'")
    _check_extra_keys(meta, obj, where, STATIC_TEST_KEYS, closed=False)
    if "note" in obj and not isinstance(obj["note"], str):
        raise meta.error(where + ("note",), f"expected text, got {obj['note']!r}")
    name = _safe_relative(meta, where + ("file",), obj["file"])
    path = root / name
    if not path.is_file():
        raise MeasurementError(path, f"static test file named in meta.json (static_test.file, line "
                               f"{meta.line(where + ('file',))}) does not exist")
    return read_static_file(path, name, note=str(obj.get("note", "")))


# ------------------------------------------------------------------- CSV
def read_csv_columns(path: Path, required_any, optional=()):
    """Parse a comma-separated file with one header line into float columns.

    ``required_any``: a list of alternative column sets; the first set fully present is
    required (e.g. [("time_s", "base_acc_m_s2", "mass_acc_m_s2"), ("time_s", ...disp)]).
    Returns (chosen columns, {name: array}, raw text lines, {name: printed resolution}): the
    printed resolution of a numeric column is 10^-d for the most decimals d (the exponent
    counted) of any of its cells, over every line.  Every defect names line and column.
    """
    try:
        text = path.read_text(encoding="utf-8-sig")  # a byte-order mark is allowed
    except (OSError, UnicodeDecodeError) as exc:
        raise MeasurementError(path, f"cannot be read as UTF-8 text: {exc}") from None
    lines = text.splitlines()
    while lines and not lines[-1].strip():
        lines.pop()
    if not lines:
        raise MeasurementError(path, "empty file (expected a header line and data)", line=1)
    header = [h.strip() for h in lines[0].split(",")]
    for j, h in enumerate(header):
        if not h:
            raise MeasurementError(path, f"empty column name (field {j + 1} of the header)", line=1)
        if header.index(h) != j:
            raise MeasurementError(path, "column name appears twice in the header", line=1, column=h)
    chosen = next((cols for cols in required_any if all(c in header for c in cols)), None)
    if chosen is None:
        options = " or ".join("{" + ", ".join(cols) + "}" for cols in required_any)
        first = required_any[0]
        missing = [c for c in first if c not in header]
        raise MeasurementError(path, f"missing column(s) {missing}: the header has {header}; "
                               f"needs {options}", line=1)
    wanted = list(chosen) + [c for c in optional if c in header and c not in chosen]
    body = lines[1:]
    if len(body) == 0:
        raise MeasurementError(path, "no data lines after the header", line=2)
    n_fields = len(header)
    idx = [header.index(c) for c in wanted]
    numeric = [c for c in wanted if c != "direction"]
    values = {c: np.empty(len(body)) for c in numeric}
    decimals = {c: None for c in numeric}
    texts = {c: [] for c in wanted if c == "direction"}
    for i, line in enumerate(body):
        fields = line.split(",")
        if len(fields) != n_fields:
            raise MeasurementError(path, f"{len(fields)} fields where the header has {n_fields}"
                                   + (" (empty line)" if not line.strip() else ""), line=i + 2)
        for c, j in zip(wanted, idx):
            cell = fields[j].strip()
            if c in texts:
                texts[c].append(cell)
                continue
            try:
                v = float(cell)
            except ValueError:
                raise MeasurementError(path, f"{cell!r} is not a number", line=i + 2, column=c) from None
            if not math.isfinite(v):
                raise MeasurementError(path, f"{cell!r}: NaN or infinite value", line=i + 2, column=c)
            limit = COLUMN_LIMITS.get(c)
            if limit is not None and abs(v) > limit:
                raise MeasurementError(path, f"{v:g} is out of physical range (|value| <= {limit:g} in the "
                                       f"column's unit; wrong units?)", line=i + 2, column=c)
            values[c][i] = v
            d = dq.printed_decimals(cell)
            if d is not None and (decimals[c] is None or d > decimals[c]):
                decimals[c] = d
    out = dict(values)
    out.update({c: np.array(v) for c, v in texts.items()})
    resolution = {c: 0.0 if d is None else 10.0 ** (-d) for c, d in decimals.items()}
    return chosen, out, lines, resolution


def check_time_column(path: Path, t: np.ndarray, sample_rate_hz: float, resolution_s: float):
    """Strictly increasing and uniform at ``sample_rate_hz``, every line: each step within
    max(1 % of 1 / sample_rate_hz, 1.01 x ``resolution_s``) of 1 / sample_rate_hz, and every
    time within max(5 % of a step, 0.51 x ``resolution_s``) of t0 + n / sample_rate_hz.
    ``resolution_s``: the column's printed resolution over the whole file (read_csv_columns:
    the finest any line prints), since a writer that drops trailing zeros prints exact
    times short and the others in full."""
    steps = np.diff(t)
    bad = np.flatnonzero(steps <= 0.0)
    if bad.size:
        i = int(bad[0]) + 1
        raise MeasurementError(path, f"time {float(t[i])!r} s does not increase (previous line has {float(t[i - 1])!r} s)",
                               line=i + 2, column="time_s")
    dt = 1.0 / sample_rate_hz
    step_tol = max(0.01 * dt, 1.01 * resolution_s)
    bad = np.flatnonzero(np.abs(steps - dt) > step_tol)
    if bad.size:
        i = int(bad[0]) + 1
        raise MeasurementError(path, f"non-uniform time: step {steps[i - 1]:.9g} s from the previous line, "
                               f"but sample_rate_hz {sample_rate_hz:g} (meta.json) means {dt:.9g} s",
                               line=i + 2, column="time_s")
    drift = t - (t[0] + dt * np.arange(t.size))
    drift_tol = max(0.05 * dt, 0.51 * resolution_s + 1e-12)
    bad = np.flatnonzero(np.abs(drift) > drift_tol)
    if bad.size:
        i = int(bad[0])
        raise MeasurementError(path, f"non-uniform time: {float(t[i])!r} s is {drift[i]:.3g} s away from "
                               f"t0 + n / sample_rate_hz (is sample_rate_hz {sample_rate_hz:g} right?)",
                               line=i + 2, column="time_s")


def read_run_file(path: Path, name: str, frequency_hz: float, amplitude_mm_pk_pk, sample_rate_hz: float) -> Run:
    """One run CSV; checks columns, numbers, ranges, time (every line), and that it spans a
    period (refused otherwise); a clipped channel is kept as a finding in ``Run.data_quality``
    (data_quality.clipping_findings: every measured channel)."""
    acc = ("time_s",) + ACC_COLUMNS
    disp = ("time_s",) + DISP_COLUMNS
    chosen, cols, lines, resolution = read_csv_columns(path, [acc, disp], optional=DISP_COLUMNS)
    t = cols["time_s"]
    if t.size < MIN_SAMPLES:
        raise MeasurementError(path, f"only {t.size} samples; need at least {MIN_SAMPLES}", line=t.size + 1)
    check_time_column(path, t, sample_rate_hz, resolution["time_s"])
    duration = float(t[-1] - t[0]) * t.size / (t.size - 1)
    if duration * frequency_hz < 1.0:
        raise MeasurementError(path, f"record spans {duration:.4g} s, less than one period of the "
                               f"excitation ({1.0 / frequency_hz:.4g} s at {frequency_hz:g} Hz)", column="time_s")
    base_disp = cols["base_disp_mm"] * 1e-3 if "base_disp_mm" in cols else None
    mass_disp = cols["mass_disp_mm"] * 1e-3 if "mass_disp_mm" in cols else None
    for c in chosen[1:]:
        if np.ptp(cols[c]) == 0.0:
            raise MeasurementError(path, "the signal is constant (dead channel?)", column=c)
    findings = []  # every measured channel, the displacements kept beside accelerations too
    for c in ACC_COLUMNS + DISP_COLUMNS:
        if c in cols:
            findings += dq.clipping_findings(name, c, cols[c], resolution[c], sample_rate_hz,
                                             "m/s^2" if c in ACC_COLUMNS else "mm")
    if chosen == acc:
        return Run(name, frequency_hz, amplitude_mm_pk_pk, t, "acceleration",
                   cols["base_acc_m_s2"], cols["mass_acc_m_s2"], base_disp, mass_disp, tuple(findings))
    return Run(name, frequency_hz, amplitude_mm_pk_pk, t, "displacement", base_disp, mass_disp,
               base_disp, mass_disp, tuple(findings))


def motion_direction(deflection_m, velocity_m_s=None) -> np.ndarray:
    """+1 where the deflection grows (compressing), -1 where it falls, per point.

    From ``velocity_m_s`` (its sign; a zero keeps the previous sign) when the file gives a
    velocity; otherwise from the path itself with hysteresis: the direction reverses only
    once the deflection has come back from its running extreme by more than
    delta = max(6 x the sensor noise, 0.2 % of the stroke) (the noise from the second
    differences, sd(diff2) / sqrt(6) for white noise), so that sensor noise near a turning
    point makes no false reversals.  The points between a turning point and its detection
    are assigned to the new direction (the reversal is placed at the extreme).
    """
    d = np.asarray(deflection_m, dtype=float)
    n = d.size
    if velocity_m_s is not None:
        v = np.asarray(velocity_m_s, dtype=float)
        sgn = np.sign(v)
        first = next((x for x in sgn if x != 0), 1.0)
        out = np.empty(n)
        cur = first
        for i, x in enumerate(sgn):
            cur = x if x != 0 else cur
            out[i] = cur
        return out
    noise = float(np.std(np.diff(d, 2)) / math.sqrt(6.0)) if n > 3 else 0.0
    delta = max(6.0 * noise, 0.002 * float(np.ptp(d)), 1e-12)
    out = np.empty(n)
    # initial direction: the first move beyond delta
    moved = np.flatnonzero(np.abs(d - d[0]) > delta)
    cur = 1.0 if not moved.size or d[moved[0]] > d[0] else -1.0
    ext_i = 0
    start = 0
    for i in range(n):
        if (d[i] - d[ext_i]) * cur > 0:
            ext_i = i
        elif abs(d[i] - d[ext_i]) > delta:
            out[start:ext_i + 1] = cur
            start = ext_i + 1
            cur = -cur
            ext_i = i
    out[start:] = cur
    return out


def read_static_file(path: Path, name: str, note: str = "") -> StaticTest:
    """static.csv: deflection_mm, force_n in the order measured (loading only, or one or more
    load/unload cycles; signed force; any zero); optional ``time_s``, ``velocity_mm_s`` and
    ``direction`` (``loading``/``unloading``, this project's addition) columns.

    A test with no spread in deflection or force is refused, and one whose path goes one way
    where both are claimed (by ``note`` or the direction column) is warned (data_quality)."""
    _, cols, _, resolution = read_csv_columns(path, [STATIC_COLUMNS], optional=("direction", "time_s", "velocity_mm_s"))
    d = cols["deflection_mm"]
    if d.size < 3:
        raise MeasurementError(path, f"only {d.size} points; a static test needs at least 3", line=d.size + 1)
    for problem in dq.static_degeneracy(name, d, cols["force_n"], resolution["deflection_mm"], resolution["force_n"]):
        raise MeasurementError(path, problem.message, column=problem.column)
    t = cols.get("time_s")
    if t is not None:
        bad = np.flatnonzero(np.diff(t) <= 0.0)
        if bad.size:
            raise MeasurementError(path, f"time {float(t[bad[0] + 1])!r} s does not increase", line=int(bad[0]) + 3,
                                   column="time_s")
    vel = cols["velocity_mm_s"] * 1e-3 if "velocity_mm_s" in cols else None
    if "direction" in cols:
        dirs = cols["direction"]
        for i, v in enumerate(dirs):
            if v not in ("loading", "unloading"):
                raise MeasurementError(path, f"{str(v)!r}: expected 'loading' or 'unloading'", line=i + 2,
                                       column="direction")
        loading = dirs == "loading"
        direction = np.where(loading, 1.0, -1.0)
    else:
        dirs = None
        direction = motion_direction(d * 1e-3, vel)
        loading = direction > 0
    findings = dq.static_findings(name, d, cols["force_n"], motion_direction(d * 1e-3, vel),
                                  resolution["deflection_mm"], resolution["force_n"], dirs, note)
    return StaticTest(name, d * 1e-3, cols["force_n"].copy(), loading, note, direction,
                      None if t is None else t.copy(), vel, tuple(findings))
