"""A study's cache and output folder under faults (issue 18 points 3, 4 and 6).

* corrupt cache entries (truncated, zero-length, key-only, a string where a number was, a
  nonsense status, a NaN) are recomputed, with a warning that counts them, and the
  results.csv of the rerun is the one a fresh run writes;
* a cache that cannot be written (read-only, a plain file, an entry replaced by a folder) is
  refused before anything is computed, exit 2 naming the path, no temporaries left;
* a different study (other name or other model) refuses an output folder that holds
  another study's results, naming the folder and that study; nothing of it changes.
"""

import ctypes
import json
import os
import subprocess
import sys
import warnings
from pathlib import Path

import pandas as pd
import pytest

from qzs_drake.analyses.study import run_study
from qzs_drake.analyses.study import runner as runner_module
from qzs_drake.analyses.study.cache import ResultCache
from qzs_drake.apps.study import main

ROOT = Path(__file__).resolve().parents[1]
PROG = "python -m qzs_drake.study"
MASSES = [10.6, 10.7, 10.8, 10.9, 11.0, 11.1, 11.2]
KINDS = ("truncated", "zero-length", "key-only", "string-valued", "nonsense-status", "nan-valued")
KEEP = ["design", "mass_kg", "status", "error", "key"]  # with the outputs: what a fresh run decides


def write_study(path, name="grid", model="seed-000", masses=MASSES):
    path.write_text(json.dumps({"schema": "qzs-study/1", "name": name, "model": model,
                                "variables": [{"path": "mass_kg", "values": list(masses)}],
                                "sampling": {"method": "grid"}, "outputs": {"statics": {"n_points": 101}}},
                               indent=1))
    return path


def run_cli(study, out, *extra):
    return main([str(study), "--out", str(out), "--workers", "1", "--no-plots", "-q", *extra])


@pytest.fixture
def evaluations(monkeypatch):
    """The designs evaluated in this process (``--workers 1``)."""
    calls = []
    real = runner_module.evaluate_design

    def counting(task):
        calls.append(task["index"])
        return real(task)

    monkeypatch.setattr(runner_module, "evaluate_design", counting)
    return calls


def corrupt(entry: Path, kind: str) -> None:
    text = entry.read_text()
    rec = json.loads(text)
    if kind == "truncated":
        entry.write_text(text[: len(text) // 2])
    elif kind == "zero-length":
        entry.write_text("")
    elif kind == "key-only":
        entry.write_text(json.dumps({"key": rec["key"]}))
    elif kind == "string-valued":
        rec["outputs"]["statics.load_n"] = "NaNope"
        entry.write_text(json.dumps(rec))
    elif kind == "nonsense-status":
        rec["status"] = "banana"
        entry.write_text(json.dumps(rec))
    elif kind == "nan-valued":
        rec["outputs"]["statics.tangent_stiffness_n_per_mm"] = float("nan")
        entry.write_text(json.dumps(rec))  # json writes NaN, and json.loads reads it back
    else:
        raise ValueError(kind)


def results(out):
    table = pd.read_csv(out / "results.csv")
    outputs = [c for c in table.columns if c.startswith("statics.")]
    return table, table[KEEP + outputs]


def no_temporaries(folder):
    return [p for p in Path(folder).rglob("*") if ".tmp" in p.name or p.name.startswith(".")]


# ------------------------------------------------------------------ corrupt entries (point 3)
def test_corrupt_cache_entries_are_recomputed_with_a_warning_that_counts_them(tmp_path, capsys, evaluations):
    study = write_study(tmp_path / "grid.json")
    out = tmp_path / "out"
    assert run_cli(study, out) == 0
    _, fresh = results(out)
    entries = sorted(out.glob("cache/*/*.json"))
    assert len(entries) == len(MASSES)
    for entry, kind in zip(entries, KINDS):
        corrupt(entry, kind)
    capsys.readouterr()
    evaluations.clear()
    assert run_cli(study, out) == 0
    err = capsys.readouterr().err
    assert f"{PROG}: warning: {len(KINDS)} corrupt cache entries" in err, err
    assert "Traceback" not in err and "UserWarning" not in err
    table, again = results(out)
    pd.testing.assert_frame_equal(again, fresh)  # complete and correct: what a fresh run wrote
    assert len(evaluations) == len(KINDS) and (~table["cached"]).sum() == len(KINDS)
    # the recomputed entries were written whole: the next run trusts every entry, without a warning
    assert run_cli(study, out) == 0
    assert "warning" not in capsys.readouterr().err
    table, third = results(out)
    pd.testing.assert_frame_equal(third, fresh)
    assert table["cached"].all() and len(evaluations) == len(KINDS)


@pytest.mark.parametrize("kind", KINDS)
def test_each_kind_of_corrupt_entry_is_counted_and_recomputed(tmp_path, kind):
    study = write_study(tmp_path / "grid.json", masses=MASSES[:2])
    out = tmp_path / "out"
    first = run_study(study, out).table
    corrupt(sorted(out.glob("cache/*/*.json"))[0], kind)
    with pytest.warns(UserWarning, match=r"^1 corrupt cache entry .* recomputed") as caught:
        again = run_study(study, out)
    assert str(out / "cache") in str(caught[0].message)
    assert (again.computed, again.from_cache) == (1, 1)
    cols = KEEP[1:] + again.study.output_columns()
    pd.testing.assert_frame_equal(again.table[cols], first[cols])
    assert again.summary["warnings"] and "corrupt cache entr" in again.summary["warnings"][0]


def test_an_entry_of_another_key_is_not_trusted(tmp_path):
    """A whole, valid entry copied under another design's name is not that design's result."""
    study = write_study(tmp_path / "grid.json", masses=MASSES[:2])
    out = tmp_path / "out"
    first = run_study(study, out).table
    a, b = sorted(out.glob("cache/*/*.json"))
    b.write_text(a.read_text())
    with pytest.warns(UserWarning, match="1 corrupt cache entry"):
        again = run_study(study, out)
    cols = again.study.output_columns()
    pd.testing.assert_frame_equal(again.table[cols], first[cols])


def test_a_cache_entry_is_whole_and_verified(tmp_path):
    cache = ResultCache(tmp_path / "cache")
    rec = {"index": 0, "key": "ab" + "0" * 62, "status": "ok", "error": None, "outputs": {"g.x_m": 1.5},
           "groups_computed": ["g"], "time_s": 0.1, "cpu_s": 0.1}
    cache.put(rec)
    assert cache.get(rec["key"]) == rec
    assert not no_temporaries(tmp_path)
    path = next((tmp_path / "cache").glob("*/*.json"))
    doc = json.loads(path.read_text())
    doc["outputs"]["g.x_m"] = 1.6  # a value changed by hand: the entry no longer verifies
    path.write_text(json.dumps(doc))
    found, problem = cache.lookup(rec["key"])
    assert found is None and "checksum" in problem
    assert cache.get(rec["key"]) is None


def test_an_interrupted_cache_write_leaves_no_temporary(tmp_path, monkeypatch):
    cache = ResultCache(tmp_path / "cache")
    rec = {"index": 0, "key": "cd" + "1" * 62, "status": "ok", "error": None, "outputs": {}, "time_s": 0.0}

    def interrupted(src, dst):
        raise KeyboardInterrupt

    monkeypatch.setattr(os, "replace", interrupted)
    with pytest.raises(KeyboardInterrupt):
        cache.put(rec)
    assert not no_temporaries(tmp_path)


# ------------------------------------------------------------------ cache faults (point 6)
def test_a_cache_that_is_a_plain_file_is_refused_before_computing(tmp_path, capsys, evaluations):
    study = write_study(tmp_path / "grid.json", masses=MASSES[:2])
    out = tmp_path / "out"
    assert run_cli(study, out) == 0
    before = (out / "results.csv").read_bytes()
    for entry in out.glob("cache/*/*.json"):
        entry.unlink()
    for sub in list((out / "cache").iterdir()):
        sub.rmdir()
    (out / "cache").rmdir()
    (out / "cache").write_text("not a folder")
    capsys.readouterr()
    evaluations.clear()
    assert run_cli(study, out) == 2
    err = capsys.readouterr().err
    assert f"{PROG}: error: " in err and str(out / "cache") in err and "internal error" not in err, err
    assert evaluations == []  # nothing was computed
    assert (out / "results.csv").read_bytes() == before and (out / "cache").read_text() == "not a folder"
    assert not no_temporaries(out)


def test_a_cache_entry_replaced_by_a_folder_is_refused_before_computing(tmp_path, capsys, evaluations):
    study = write_study(tmp_path / "grid.json", masses=MASSES[:3])
    out = tmp_path / "out"
    assert run_cli(study, out) == 0
    entry = sorted(out.glob("cache/*/*.json"))[1]
    entry.unlink()
    entry.mkdir()
    capsys.readouterr()
    evaluations.clear()
    assert run_cli(study, out) == 2
    err = capsys.readouterr().err
    assert str(entry) in err and "folder" in err and "internal error" not in err, err
    assert evaluations == []
    assert entry.is_dir() and not no_temporaries(out)


def test_a_cache_subfolder_that_is_a_file_is_refused_before_computing(tmp_path, capsys, evaluations):
    study = write_study(tmp_path / "grid.json", masses=MASSES[:2])
    out = tmp_path / "out"
    assert run_cli(study, out) == 0
    entry = sorted(out.glob("cache/*/*.json"))[0]
    entry.unlink()
    entry.parent.rmdir()
    entry.parent.write_text("")
    capsys.readouterr()
    evaluations.clear()
    assert run_cli(study, out) == 2
    err = capsys.readouterr().err
    assert str(entry.parent) in err and "internal error" not in err, err
    assert evaluations == [] and not no_temporaries(out)


def _without_root_override():
    """preexec_fn: drop CAP_DAC_OVERRIDE and CAP_DAC_READ_SEARCH from the bounding set, so that
    root, too, is refused a read-only folder (the command is then run as users run it)."""
    if os.geteuid() != 0:
        return
    libc = ctypes.CDLL(None, use_errno=True)
    for cap in (1, 2):
        if libc.prctl(24, cap, 0, 0, 0) != 0:  # PR_CAPBSET_DROP
            raise OSError(ctypes.get_errno(), "prctl(PR_CAPBSET_DROP)")


def test_a_read_only_cache_is_refused_before_computing(tmp_path):
    out = tmp_path / "out"
    assert run_cli(write_study(tmp_path / "grid.json", masses=MASSES[:1]), out) == 0
    bigger = write_study(tmp_path / "grid2.json", masses=MASSES[:2])  # the same study, one design more
    before = {p: p.read_bytes() for p in out.rglob("*") if p.is_file()}
    folders = [out / "cache", *(p for p in (out / "cache").iterdir())]
    for f in folders:
        f.chmod(0o555)
    try:
        env = dict(os.environ, PYTHONPATH=str(ROOT), MPLBACKEND="Agg")
        done = subprocess.run([sys.executable, "-m", "qzs_drake.study", str(bigger), "--out", str(out), "--workers",
                               "1", "--no-plots"], capture_output=True, text=True, env=env, timeout=300,
                              preexec_fn=_without_root_override)
        after_refusal = {p: p.read_bytes() for p in out.rglob("*") if p.is_file()}
        # the study whose designs are all in the cache needs to write nothing there: it runs
        again = subprocess.run([sys.executable, "-m", "qzs_drake.study", str(tmp_path / "grid.json"), "--out",
                                str(out), "--workers", "1", "--no-plots"], capture_output=True, text=True, env=env,
                               timeout=300, preexec_fn=_without_root_override)
    finally:
        for f in folders:
            f.chmod(0o755)
    assert done.returncode == 2, done.stderr
    assert f"{PROG}: error: " in done.stderr and str(out / "cache") in done.stderr, done.stderr
    assert "internal error" not in done.stderr and "from cache" not in done.stdout  # no summary: nothing ran
    assert after_refusal == before  # nothing written or changed
    assert again.returncode == 0 and "from cache 1" in again.stdout, again.stderr
    assert not no_temporaries(out)


# ------------------------------------------------------------------ another study's folder (point 4)
def test_another_study_refuses_the_folder_of_an_earlier_one(tmp_path, capsys):
    first = write_study(tmp_path / "grid.json")
    out = tmp_path / "out"
    assert run_cli(first, out) == 0
    snapshot = {p: p.read_bytes() for p in out.rglob("*") if p.is_file()}
    capsys.readouterr()
    other = tmp_path / "other.json"  # other name, other model
    other.write_text(json.dumps({"schema": "qzs-study/1", "name": "other-kh", "model": "dmax",
                                 "variables": [{"path": "suspension.oblique_stiffness_n_per_mm",
                                                "values": [4.2, 4.3]}],
                                 "sampling": {"method": "grid"}, "outputs": {"statics": {}}}))
    assert run_cli(other, out) == 2
    err = capsys.readouterr().err
    assert f"--out {out}" in err and "'grid'" in err and "'other-kh'" in err and "internal error" not in err, err
    damped = json.loads((ROOT / "qzs_drake" / "params" / "seed-000.json").read_text())
    damped["damping"]["c_n_s_per_mm"] = 2.0 * damped["damping"]["c_n_s_per_mm"] + 0.1
    (tmp_path / "damped.json").write_text(json.dumps(damped))
    for changed in (write_study(tmp_path / "renamed.json", name="grid-2"),  # other name, same model
                    write_study(tmp_path / "remodelled.json", model="damped.json")):  # same name, other model
        assert run_cli(changed, out) == 2
        err = capsys.readouterr().err
        assert f"--out {out}" in err and "internal error" not in err, err
    assert {p: p.read_bytes() for p in out.rglob("*") if p.is_file()} == snapshot  # nothing changed
    # the same study again resumes there, every design from its cache
    _, fresh = results(out)
    assert run_cli(first, out) == 0
    table, again = results(out)
    pd.testing.assert_frame_equal(again, fresh)
    assert table["cached"].all()


def test_the_same_study_from_another_folder_resumes(tmp_path, monkeypatch):
    """The study is named by its name and its model's content, not by the path typed."""
    study = write_study(tmp_path / "grid.json", masses=MASSES[:2])
    out = tmp_path / "out"
    assert run_cli(study, out) == 0
    monkeypatch.chdir(tmp_path)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        again = run_study("grid.json", "out")
    assert again.from_cache == 2
