"""The study's results: a tidy table (one row per design), target probabilities and
Sobol' indices.

Columns of the table: ``design``, ``block`` and ``row`` (a Saltelli design's matrix and row),
every variable (its path, units in the name, e.g. ``stack.springs[0].thickness_mm``),
every output (``group.name``, units in the name), ``status`` (ok / invalid / failed),
``error``, ``groups_computed`` (the output groups that finished: a design whose linear
group failed keeps its statics), ``time_s`` and ``cpu_s`` (the design's evaluation time, wall
and CPU), ``cached`` (taken from the cache by this run) and ``key`` (the hash of its inputs).
An output that is not defined for a design (no QZS band, no isolation within the sweep) is
empty (NaN).
"""

from __future__ import annotations

import math

import numpy as np

from qzs_drake.plotting.study import valid_rows  # noqa: F401  (the table's own test, re-exported)

from qzs_drake.analyses.study.sampling import sobol_indices

FIXED_LEFT = ("design", "block", "row")
FIXED_RIGHT = ("status", "error", "groups_computed", "time_s", "cpu_s", "cached", "key")


def build_table(study, designs, records: dict, cached_keys=frozenset(), keys=None):
    """A pandas DataFrame of ``designs`` with their ``records`` (by key)."""
    import pandas as pd

    var_cols = [v.column for v in study.variables]
    out_cols = study.output_columns()
    rows = []
    for d, key in zip(designs, keys):
        rec = records.get(key, {"status": "missing", "error": "not computed", "outputs": {}, "time_s": None})
        row = {"design": d.index, "block": d.block, "row": d.row}
        row.update({c: d.values[c] for c in var_cols})
        row.update({c: rec["outputs"].get(c) for c in out_cols})
        row.update(status=rec["status"], error=rec.get("error"),
                   groups_computed=" ".join(rec.get("groups_computed", [])),
                   time_s=rec.get("time_s"), cpu_s=rec.get("cpu_s"), cached=key in cached_keys, key=key)
        rows.append(row)
    table = pd.DataFrame(rows, columns=list(FIXED_LEFT) + var_cols + out_cols + list(FIXED_RIGHT))
    for c in out_cols:  # numeric where the column is numeric or empty; bools stay bools
        col = table[c]
        if col.map(lambda v: v is None or (isinstance(v, (int, float)) and not isinstance(v, bool))).all():
            table[c] = pd.to_numeric(col, errors="coerce").astype(float)
    return table


def sample_rows(study, table):
    """Rows that are samples of the inputs' distribution: every row, but only A and B of a
    Saltelli design (its AB_i rows mix them)."""
    if study.method == "saltelli":
        return table[table["block"].isin(["A", "B"])]
    return table


def wilson_interval(k: int, n: int, z: float = 1.959964) -> tuple:
    """95 % Wilson score interval of a proportion k/n (Wilson 1927, JASA 22, 209-212)."""
    if n == 0:
        return (math.nan, math.nan)
    p = k / n
    den = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / den
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
    return (max(0.0, centre - half), min(1.0, centre + half))


def target_probabilities(study, table) -> list[dict]:
    """For each target: the share of sample designs meeting every condition, with its 95 %
    Wilson interval, over the designs whose output groups of the target were computed;
    the others (invalid, or that group failed) are counted apart (``n_not_ok``)."""
    rows = sample_rows(study, table)
    out = []
    for t in study.targets:
        ok = rows[valid_rows(rows, [c.output for c in t.conditions])]
        meets = np.ones(len(ok), dtype=bool)
        for c in t.conditions:
            meets &= np.array([c.holds(v) for v in ok[c.output]], dtype=bool)
        k, n = int(meets.sum()), len(ok)
        out.append({"label": t.label, "probability": k / n if n else math.nan, "ci95": list(wilson_interval(k, n)),
                    "n_meeting": k, "n_ok": n, "n_not_ok": int(len(rows) - n),
                    "conditions": [{"output": c.output, "min": c.low, "max": c.high} for c in t.conditions]})
    return out


def sensitivity(study, table) -> dict:
    """First-order and total Sobol' indices of every numeric output, per variable (or per
    study-file entry, ``"groups": "entries"``), when the sampling is ``saltelli``; ``{}``
    otherwise.  ``{output: {"first_order": {var: S1}, "total": {var: ST}, "first_order_ci95":
    {var: [lo, hi]}, "total_ci95": ..., "n": rows used}}`` (a row j counts when A_j, B_j and every
    AB_i,j were computed)."""
    if study.method != "saltelli":
        return {}
    names = [label for label, _ in study.sensitivity_groups]
    out = {}
    for col in study.output_columns():
        if table[col].dtype.kind != "f":
            continue

        def block(name):
            b = table[table["block"] == name].sort_values("row")
            return np.where(valid_rows(b, [col]), b[col].to_numpy(dtype=float), np.nan)

        res = sobol_indices(block("A"), block("B"), np.array([block(f"AB{i}") for i in range(len(names))]))
        if res["n"] < 2:
            continue
        out[col] = {"first_order": dict(zip(names, res["first_order"])), "total": dict(zip(names, res["total"])),
                    "first_order_ci95": {k: [lo, hi] for k, lo, hi in zip(names, *res["first_order_ci95"])},
                    "total_ci95": {k: [lo, hi] for k, lo, hi in zip(names, *res["total_ci95"])},
                    "n": res["n"]}
    return out


def output_statistics(study, table) -> dict:
    """Mean, std, 5/50/95 % quantiles of every numeric output over the sample rows whose
    group was computed (an output not defined for a design is left out)."""
    rows = sample_rows(study, table)
    out = {}
    for col in study.output_columns():
        if col not in rows or rows[col].dtype.kind != "f":
            continue
        v = rows.loc[valid_rows(rows, [col]), col].dropna().to_numpy()
        if len(v):
            q = np.quantile(v, [0.05, 0.5, 0.95])
            out[col] = {"mean": float(v.mean()), "std": float(v.std(ddof=1)) if len(v) > 1 else 0.0,
                        "q05": float(q[0]), "median": float(q[1]), "q95": float(q[2]), "n": int(len(v))}
    return out
