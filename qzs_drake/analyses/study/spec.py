"""The study file (schema ``qzs-study/1``): strict JSON; every error names file, line, key.

::

    {"schema": "qzs-study/1", "name": "...", "description": "...",
     "model": "seed-000",                       # a shipped model, or a model file (relative to the study)
     "variables": [
       {"path": "mass_kg", "range": [10.7, 11.2]},                       # uniform (grid: + "steps")
       {"path": "mass_kg", "values": [10.7, 11.0, 11.2]},                # grid only
       {"path": "stack.springs[*].thickness_mm", "tolerance": "DIN EN 16983"},
       {"path": "stack.springs[*].youngs_modulus_gpa",
        "distribution": {"type": "normal", "std_rel": 0.02}},            # mean: the nominal
       {"path": "stack.springs[*].cone_height_mm", "values": [0.6, 0.7], "tied": true}],
     "sampling": {"method": "monte_carlo" | "lhs" | "sobol" | "saltelli" | "grid", "n": 200, "seed": 0,
                  "groups": "variables" | "entries"},   # saltelli: indices per variable or per entry
     "outputs": {"statics": {...}, "linear": {}, "frequency_response": {...}, "ride": {...}},
     "targets": [{"label": "QZS at 110 N +/- 5 %",
                  "conditions": [{"output": "statics.qzs_load_n", "near": 110, "rel_tol": 0.05},
                                 {"output": "statics.min_stiffness_n_per_mm", "min": 0, "max": 2}]}]}

The model is a model file of any format (``models.py``); variables are paths into its document
(``paths.py``: ``stack.springs[1].cone_height_mm`` of ``seed-000.json``,
``elements[0].springs[1].cone_height_mm`` or ``elements[name=stack].springs[1].cone_height_mm``
and ``bodies[0].mass_kg`` of a ``qzs-model/1`` file); the outputs offered are those of what the
model has (``outputs.py``).  Variables: ``[*]`` expands to one independent variable per list
element, or, with ``"tied": true``, one variable whose value every element takes.  Distributions: ``uniform``
(``low``/``high`` or ``low_rel``/``high_rel`` x nominal), ``normal`` (``mean`` or
``mean_rel``, default the nominal; ``std`` or ``std_rel``; optional truncation
``low``/``high``), ``triangular`` (``low``, ``mode`` (default nominal), ``high``).
``"tolerance": "DIN EN 16983"`` on ``thickness_mm``, ``free_height_mm``,
``outer_diameter_mm`` or ``inner_diameter_mm`` of a disk: the standard's limits
(``tolerances.py``), uniform between them, or ``"distribution": "normal"``: the band's
centre, a third of its half-width as std, truncated to the band.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path

from qzs_drake.analyses.study import paths as P
from qzs_drake.analyses.study import tolerances
from qzs_drake.analyses.study.checks import Where
from qzs_drake.analyses.study.jsonpos import JsonSyntaxError, join_path, loads_with_lines
from qzs_drake.analyses.study.models import read_design, resolve_model
from qzs_drake.analyses.study.outputs import OUTPUT_GROUPS, offered_groups, output_group
from qzs_drake.analyses.study.sampling import SAMPLERS, Marginal, sample
from qzs_drake.errors import InputError
from qzs_drake.params.loading import keypath_name
from qzs_drake.physics.disk_stack import NoEquilibriumError
from qzs_drake.schemas import first_problem

SCHEMA = "qzs-study/1"
STUDIES_DIR = Path(__file__).resolve().parents[2] / "studies"
TOLERANCE_NAMES = ("DIN EN 16983",)


@dataclass(frozen=True)
class Variable:
    column: str  # the path as a column name (the tied path, or one concrete path)
    paths: tuple  # concrete paths that take this value
    marginal: Marginal
    nominal: float
    source: str = ""  # "tolerance DIN EN 16983" etc.
    entry: str = ""  # the study file's path for it, as written (with [*])


@dataclass(frozen=True)
class Condition:
    output: str  # column, "group.name"
    low: float | None
    high: float | None

    def holds(self, value) -> bool:
        if value is None or isinstance(value, str):
            return False
        try:
            v = float(value)
        except (TypeError, ValueError):
            return False
        if v != v:  # NaN
            return False
        return (self.low is None or v >= self.low) and (self.high is None or v <= self.high)


@dataclass(frozen=True)
class Target:
    label: str
    conditions: tuple


@dataclass(frozen=True)
class Design:
    index: int
    values: dict  # column -> value
    assignments: dict  # concrete path -> value
    block: str = ""
    row: int = -1


@dataclass
class Study:
    name: str
    description: str
    source: str  # the study file
    model_source: str
    model_schema: str
    model_data: dict  # the model file's document (design variables are paths into it)
    model: object  # its RigModel (the nominal design)
    variables: list
    method: str
    n: int | None
    seed: int
    outputs: dict  # group -> options
    targets: list = field(default_factory=list)
    group_by: str = "variables"  # saltelli: Sobol' indices per variable or per study-file entry

    @property
    def sensitivity_groups(self) -> list:
        """[(label, [variable indices])]: one per variable, or one per study-file entry (its
        path as written, e.g. ``stack.springs[*].thickness_mm``: both disks' thickness)."""
        if self.group_by == "variables":
            return [(v.column, [i]) for i, v in enumerate(self.variables)]
        out = {}
        for i, v in enumerate(self.variables):
            out.setdefault(v.entry, []).append(i)
        return list(out.items())

    @property
    def groups(self) -> dict:
        """{name: OutputGroup} of the output groups the model gets (``outputs.offered_groups``)."""
        return offered_groups(self.model)

    def output_columns(self) -> list[str]:
        return [f"{g}.{c}" for g, opts in self.outputs.items() for c in output_group(g).columns(opts)]

    def designs(self) -> list[Design]:
        points = sample(self.method, [v.marginal for v in self.variables], self.n, self.seed,
                        groups=[g for _, g in self.sensitivity_groups] if self.method == "saltelli" else None)
        out = []
        for i, pt in enumerate(points):
            values = {v.column: val for v, val in zip(self.variables, pt.values)}
            assign = {p: val for v, val in zip(self.variables, pt.values) for p in v.paths}
            out.append(Design(i, values, assign, pt.block, pt.row))
        return out


def shipped_studies() -> dict[str, Path]:
    """Shipped study files (``qzs_drake/studies/*.json``) by name.

    Examples
    --------
    >>> sorted(shipped_studies())
    ['dmax-damping-kh', 'seed-000-tolerance', 'two-mass-mount-stiffness']
    """
    return {p.stem: p for p in sorted(STUDIES_DIR.glob("*.json"))}


def resolve_study(name_or_path: str | Path) -> Path:
    """The file of a shipped study's name, or ``name_or_path`` itself when it is a file.

    Raises
    ------
    qzs_drake.errors.InputError
        Neither (the message lists the shipped names).
    """
    shipped = shipped_studies()
    if str(name_or_path) in shipped:
        return shipped[str(name_or_path)]
    path = Path(name_or_path)
    if path.is_file():
        return path
    raise InputError(f"study {str(name_or_path)!r}: neither a shipped study ({sorted(shipped)}) nor a file")


def load_study(name_or_path: str | Path) -> Study:
    """Read and check a study file (a shipped name or a path); InputError names the culprit.

    Parameters
    ----------
    name_or_path : str or Path
        A shipped study (:func:`shipped_studies`) or a ``qzs-study/1`` file; a model path
        in it is relative to the file.

    Returns
    -------
    Study
        See :func:`parse_study`.

    Raises
    ------
    qzs_drake.errors.InputError
        An unknown name, an unreadable file, or anything :func:`parse_study` refuses.

    Examples
    --------
    >>> study = load_study("dmax-damping-kh")
    >>> study.method, [v.column for v in study.variables], len(study.designs())
    ('grid', ['suspension.damping_n_s_per_mm', 'suspension.oblique_stiffness_n_per_mm'], 9)
    """
    path = resolve_study(name_or_path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise InputError(f"{path}: cannot read the study file ({exc.strerror})") from None
    return parse_study(text, str(path), base_dir=str(path.parent))


def parse_study(text: str, file: str = "<study>", base_dir: str | None = None) -> Study:
    """Parse and check the text of a ``qzs-study/1`` file (module docstring; schema
    ``qzs_drake/schemas/study.schema.json``).

    Strict JSON; the model is resolved and read by its format's own reader (a RigModel);
    every variable's path must exist in its document and be a number; the outputs are those
    offered for what the model has; last, the document is validated against the shipped JSON
    Schema.

    Parameters
    ----------
    text : str
        The study file's text.
    file : str
        What the messages call it.
    base_dir : str, optional
        Where a model path is relative to (None: the current folder).

    Returns
    -------
    Study
        ``variables``, ``method``, ``n``, ``seed``, ``outputs``, ``targets``; ``designs()``
        draws the sample, ``output_columns()`` names the results.

    Raises
    ------
    qzs_drake.errors.InputError
        ``"<file>: line <n>: <key path>: <what is wrong>"``.

    Examples
    --------
    >>> import json
    >>> text = json.dumps({"schema": "qzs-study/1", "name": "mass", "model": "seed-000",
    ...                    "variables": [{"path": "mass_kg", "values": [10.7, 11.2]}],
    ...                    "sampling": {"method": "grid"}, "outputs": {"statics": {"n_points": 101}}})
    >>> study = parse_study(text)
    >>> [d.values for d in study.designs()], study.output_columns()[0]
    ([{'mass_kg': 10.7}, {'mass_kg': 11.2}], 'statics.load_n')
    >>> parse_study(text.replace('"grid"', '"gird"'), "my-study.json")
    Traceback (most recent call last):
    ...
    qzs_drake.errors.InputError: my-study.json: line 1: sampling.method: must be one of ['grid', 'monte_carlo', 'lhs', 'sobol', 'saltelli'], got 'gird'
    """
    try:
        data, lines = loads_with_lines(text)
    except JsonSyntaxError as exc:
        raise InputError(f"{file}: {exc}") from None
    w = Where(file, lines)
    w.keys(data, "", required=("schema", "name", "model", "variables", "sampling", "outputs"),
           optional=("description", "citations", "notes", "targets"))
    if data["schema"] != SCHEMA:
        raise w.error("schema", f"must be {SCHEMA!r}, got {data['schema']!r}")
    if not isinstance(data["name"], str) or not data["name"]:
        raise w.error("name", "expected a non-empty string")
    if not isinstance(data["model"], str):
        raise w.error("model", "expected a shipped model's name or a path to a model file")
    try:
        model_path, model_data, schema = resolve_model(data["model"], base_dir)
        model = read_design(model_data, schema, str(model_path), str(model_path))
    except (InputError, NoEquilibriumError) as exc:
        raise w.error("model", str(exc)) from None
    samp = w.keys(data["sampling"], "sampling", required=("method",), optional=("n", "seed", "groups"))
    method = w.choice(samp, "method", "sampling", SAMPLERS)
    if method == "grid":
        if "n" in samp:
            raise w.error("sampling.n", "a grid has no n: its size is the product of the variables' values")
        n = None
    else:
        n = w.number(samp, "n", "sampling", low=2 if method == "saltelli" else 1, high=1_000_000, integer=True)
    seed = w.number(samp, "seed", "sampling", low=0, integer=True, default=0)
    variables = _parse_variables(data["variables"], w, model_data, method)
    group_by = w.choice(samp, "groups", "sampling", ("variables", "entries"), default="variables")
    if group_by == "entries" and method != "saltelli":
        raise w.error("sampling.groups", "groups of variables are for Sobol' indices: method 'saltelli'")
    outputs = _parse_outputs(data["outputs"], w, model)
    study = Study(name=data["name"], description=w.text(data, "description", ""), source=file,
                  model_source=str(model_path), model_schema=schema, model_data=model_data, model=model,
                  variables=variables, method=method, n=n, seed=seed, outputs=outputs, group_by=group_by)
    study.targets = _parse_targets(data.get("targets", []), w, study.output_columns())
    if method == "grid":
        size = 1
        for v in variables:
            size *= len(v.marginal.values)
        if size > 1_000_000:
            raise w.error("variables", f"the grid has {size} designs; more than 1000000")
    _check_schema(data, w)
    return study


def _check_schema(data: dict, w: Where) -> None:
    """The study file against the shipped JSON Schema (qzs_drake/schemas/study.schema.json),
    after the checks above, whose messages come first."""
    problem = first_problem(data, SCHEMA)
    if problem is not None:
        raise w.error(keypath_name(problem.keypath), f"{problem.message} (schema {SCHEMA})")


def _parse_variables(items, w: Where, model_data, method):
    if not isinstance(items, list) or not items:
        raise w.error("variables", "expected a non-empty list of design variables")
    out, seen = [], {}
    counted = [it["path"][:-len(".count")] for it in items
               if isinstance(it, dict) and isinstance(it.get("path"), str) and it["path"].endswith(".count")]
    for i, item in enumerate(items):
        p = join_path("variables", i)
        w.keys(item, p, required=("path",), optional=("values", "range", "steps", "distribution", "tolerance",
                                                      "tied"))
        try:
            concrete = P.expand(item["path"], model_data)
        except InputError as exc:
            raise w.error(join_path(p, "path"), str(exc)) from None
        tied = item.get("tied", False)
        if not isinstance(tied, bool):
            raise w.error(join_path(p, "tied"), f"expected true or false, got {tied!r}")
        if tied and "tolerance" in item:
            raise w.error(join_path(p, "tied"), "a tolerance applies to each part independently; remove tied")
        groups = [tuple(concrete)] if tied else [(c,) for c in concrete]
        for lst in counted:
            if not tied and any(c.startswith(lst + "[") for c in concrete):
                raise w.error(join_path(p, "path"), f"the length of {lst} is a design variable: a per-element "
                                                    f"variable on it must be tied (\"tied\": true) with [*]")
        for paths in groups:
            for c in paths:
                if c in seen:
                    raise w.error(join_path(p, "path"), f"{c} is already set by variables[{seen[c]}]")
                seen[c] = i
            column = item["path"] if tied else paths[0]
            nominal = P.get_value(model_data, paths[0])
            if tied:
                paths = (item["path"],)  # expanded per design, after any count is applied
            if isinstance(nominal, bool) or not isinstance(nominal, (int, float)):
                raise w.error(join_path(p, "path"), f"{paths[0]} is {nominal!r}, not a number")
            marginal, src = _marginal(item, w, p, method, model_data, paths[0], float(nominal))
            out.append(Variable(column, paths, marginal, float(nominal), src, item["path"]))
    return out


def _marginal(item, w: Where, p, method, model_data, path, nominal):
    tol_shape = item.get("distribution") if "tolerance" in item and isinstance(item.get("distribution"), str) else None
    given = [k for k in ("values", "range", "distribution", "tolerance") if k in item
             and not (k == "distribution" and tol_shape is not None)]
    if len(given) != 1:
        raise w.error(p, f"give exactly one of values, range, distribution, tolerance (got {given or 'none'})")
    kind = given[0]
    if P.parse_path(path)[-1] == P.COUNT_KEY and kind != "values":
        raise w.error(p, "a count takes a list of whole numbers: \"values\": [1, 2, 3]")
    if "steps" in item and not (kind == "range" and method == "grid"):
        raise w.error(join_path(p, "steps"), "steps belongs to a range in a grid")
    if method == "grid" and kind not in ("values", "range"):
        raise w.error(p, f"a grid needs values (or a range with steps), not a {kind}")
    if kind == "values":
        if method != "grid":
            raise w.error(join_path(p, "values"), f"values make a grid; sampling {method!r} needs a range, "
                                                 "a distribution or a tolerance")
        vals = w.numbers(item, "values", p)
        if P.parse_path(path)[-1] == P.COUNT_KEY and any(v != int(v) or v < 1 for v in vals):
            raise w.error(join_path(p, "values"), f"a count must be whole numbers >= 1, got {item['values']}")
        return Marginal("values", values=tuple(vals)), "values"
    if kind == "range":
        lo, hi = w.numbers(item, "range", p, min_len=2)[:2]
        if len(item["range"]) != 2 or not lo < hi:
            raise w.error(join_path(p, "range"), f"expected [low, high] with low < high, got {item['range']}")
        if method == "grid":
            steps = w.number(item, "steps", p, low=2, high=100_000, integer=True)
            return Marginal("values", values=tuple(lo + (hi - lo) * k / (steps - 1) for k in range(steps))), "range"
        return Marginal("uniform", low=lo, high=hi), "range"
    if kind == "tolerance":
        name = w.choice(item, "tolerance", p, TOLERANCE_NAMES)
        dim = P.parse_path(path)[-1]
        if dim not in tolerances.DIMENSIONS:
            raise w.error(join_path(p, "path"), f"{name} tolerances apply to a disk's {list(tolerances.DIMENSIONS)}, "
                                                f"not {dim!r}")
        disk_path = P.format_path(P.parse_path(path)[:-1])
        t = P.get_value(model_data, P.format_path(P.parse_path(path)[:-1] + ["thickness_mm"]))
        try:
            lo, hi = tolerances.tolerance_band_mm(dim, nominal, float(t))
        except InputError as exc:
            raise w.error(join_path(p, "path"), f"{disk_path}: {exc}") from None
        if tol_shape is None or tol_shape == "uniform":
            return Marginal("uniform", low=lo, high=hi), f"tolerance {name}, uniform"
        if tol_shape != "normal":
            raise w.error(join_path(p, "distribution"), f"with a tolerance: 'uniform' or 'normal', got {tol_shape!r}")
        return (Marginal("normal", low=lo, high=hi, mean=0.5 * (lo + hi), std=(hi - lo) / 6.0),
                f"tolerance {name}, normal")
    dist = item["distribution"]
    dp = join_path(p, "distribution")
    w.keys(dist, dp, required=("type",), optional=("low", "high", "low_rel", "high_rel", "mean", "mean_rel",
                                                   "std", "std_rel", "mode"))
    typ = w.choice(dist, "type", dp, ("uniform", "normal", "triangular"))
    allowed = {"uniform": {"type", "low", "high", "low_rel", "high_rel"},
               "normal": {"type", "mean", "mean_rel", "std", "std_rel", "low", "high"},
               "triangular": {"type", "low", "mode", "high"}}[typ]
    for k in dist:
        if k not in allowed:
            raise w.error(join_path(dp, k), f"not a parameter of a {typ} distribution ({sorted(allowed - {'type'})})")

    def abs_or_rel(key, default=None):
        if key in dist and f"{key}_rel" in dist:
            raise w.error(dp, f"give {key} or {key}_rel, not both")
        if key in dist:
            return w.number(dist, key, dp)
        if f"{key}_rel" in dist:
            return w.number(dist, f"{key}_rel", dp) * nominal
        if default is None:
            raise w.error(dp, f"missing {key} (or {key}_rel)")
        return default

    if typ == "uniform":
        lo, hi = abs_or_rel("low"), abs_or_rel("high")
        if not lo < hi:
            raise w.error(dp, f"needs low < high, got {lo:g}, {hi:g}")
        return Marginal("uniform", low=lo, high=hi), "distribution"
    if typ == "normal":
        mean, std = abs_or_rel("mean", nominal), abs_or_rel("std")
        if not std > 0:
            raise w.error(dp, f"std must be > 0, got {std:g}")
        lo = w.number(dist, "low", dp) if "low" in dist else None
        hi = w.number(dist, "high", dp) if "high" in dist else None
        if lo is not None and hi is not None and not lo < hi:
            raise w.error(dp, f"needs low < high, got {lo:g}, {hi:g}")
        return Marginal("normal", low=lo, high=hi, mean=mean, std=std), "distribution"
    lo, hi = w.number(dist, "low", dp), w.number(dist, "high", dp)
    mode = w.number(dist, "mode", dp, default=nominal)
    if not lo <= mode <= hi or not lo < hi:
        raise w.error(dp, f"needs low <= mode <= high and low < high, got {lo:g}, {mode:g}, {hi:g}")
    return Marginal("triangular", low=lo, high=hi, mode=mode), "distribution"


def _parse_outputs(obj, w: Where, model):
    offered = offered_groups(model)
    if isinstance(obj, dict):
        for g in obj:
            if g in OUTPUT_GROUPS and g not in offered:
                raise w.error(join_path("outputs", g), f"unknown key {g!r} for this model: "
                                                       f"{OUTPUT_GROUPS[g].offered(model)}; its outputs are "
                                                       f"{sorted(offered)}")
    w.keys(obj, "outputs", optional=tuple(offered))
    if not obj:
        raise w.error("outputs", f"choose at least one of {list(offered)} (model {model.name!r})")
    return {g: offered[g].parse(opts, w, join_path("outputs", g), model) for g, opts in obj.items()}


def _parse_targets(items, w: Where, columns):
    if not isinstance(items, list):
        raise w.error("targets", "expected a list")
    out = []
    for i, t in enumerate(items):
        p = join_path("targets", i)
        w.keys(t, p, required=("label", "conditions"))
        if not isinstance(t["label"], str) or not t["label"]:
            raise w.error(join_path(p, "label"), "expected a non-empty string")
        conds = t["conditions"]
        if not isinstance(conds, list) or not conds:
            raise w.error(join_path(p, "conditions"), "expected a non-empty list")
        parsed = []
        for j, c in enumerate(conds):
            cp = join_path(join_path(p, "conditions"), j)
            w.keys(c, cp, required=("output",), optional=("min", "max", "near", "rel_tol"))
            if c["output"] not in columns:
                raise w.error(join_path(cp, "output"), f"{c['output']!r} is not an output of this study; "
                                                      f"outputs are {columns}")
            if "near" in c or "rel_tol" in c:
                if not ("near" in c and "rel_tol" in c) or "min" in c or "max" in c:
                    raise w.error(cp, "give near with rel_tol, or min and/or max")
                near = w.number(c, "near", cp)
                tol = w.number(c, "rel_tol", cp, low=0.0, low_inclusive=False, high=10.0)
                lo, hi = sorted((near * (1 - tol), near * (1 + tol)))
            else:
                if "min" not in c and "max" not in c:
                    raise w.error(cp, "give min and/or max (or near with rel_tol)")
                lo = w.number(c, "min", cp) if "min" in c else None
                hi = w.number(c, "max", cp) if "max" in c else None
                if lo is not None and hi is not None and lo > hi:
                    raise w.error(cp, f"min {lo:g} > max {hi:g}")
            parsed.append(Condition(c["output"], lo, hi))
        out.append(Target(t["label"], tuple(parsed)))
    return out


def with_sampling(study: Study, n: int | None = None, seed: int | None = None) -> Study:
    """``study`` with its sample size and/or seed replaced (the command's ``--n`` and ``--seed``),
    checked as the file's ``sampling.n`` and ``sampling.seed`` are; None keeps the file's.

    Raises
    ------
    qzs_drake.errors.InputError
        Naming ``--n`` or ``--seed``: an n for a grid (its size is the product of its
        variables' values), an n out of its bounds (Saltelli >= 2, others >= 1; at most
        1000000), a negative seed.

    Examples
    --------
    >>> study = with_sampling(load_study("seed-000-tolerance"), n=16, seed=3)
    >>> study.n, study.seed, len(study.designs())
    (16, 3, 128)
    """
    changes = {}
    if n is not None:
        if study.method == "grid":
            raise InputError(f"--n {n}: study {study.name!r} is a grid: its size is the product of its variables' "
                             "values (it has no n)")
        low = 2 if study.method == "saltelli" else 1
        if isinstance(n, bool) or not isinstance(n, int) or not low <= n <= 1_000_000:
            raise InputError(f"--n {n}: a {study.method} sample needs an integer n from {low} to 1000000")
        changes["n"] = n
    if seed is not None:
        if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
            raise InputError(f"--seed {seed}: must be an integer >= 0")
        changes["seed"] = seed
    return replace(study, **changes) if changes else study


def nominal_design(study: Study) -> Design:
    """The model as given (every variable at its nominal value): the reference design."""
    values = {v.column: v.nominal for v in study.variables}
    return Design(-1, values, {p: v.nominal for v in study.variables for p in v.paths}, "nominal")


__all__ = ["Study", "Variable", "Design", "Target", "Condition", "load_study", "parse_study", "shipped_studies",
           "resolve_study", "nominal_design", "with_sampling", "SCHEMA", "STUDIES_DIR"]
