"""SIGTERM is handled like Ctrl-C (issue 18 point 5): ``kill PID`` of ``study --workers 2``,
``calibrate --jobs 2`` or ``compare --jobs 2`` ends its workers, prints one line
``<prog>: terminated``, exits 143 (128 + 15; Ctrl-C: 130), leaves nothing half-written, and
no process of its group is alive 5 s later (so a caller reading its output is not left
waiting on workers that hold the pipe)."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
ENV = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""), MPLBACKEND="Agg")

pytestmark = pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads the process table in /proc")


def group_members(pgid: int) -> list:
    """Live (not zombie) processes of process group ``pgid``."""
    out = []
    for d in os.listdir("/proc"):
        if not d.isdigit():
            continue
        try:
            stat = Path(f"/proc/{d}/stat").read_text()
        except OSError:
            continue
        fields = stat.rsplit(")", 1)[1].split()  # state, ppid, pgrp, ...
        if int(fields[2]) == pgid and fields[0] != "Z":
            out.append(int(d))
    return out


def terminate_when_busy(cmd, cwd, workers: int, settle_s: float = 2.0, timeout_s: float = 240.0):
    """Start ``cmd`` in its own session, wait until it has ``workers`` worker processes (and
    ``settle_s`` more, so they are busy), send SIGTERM to the command alone (``kill PID``);
    returns (exit code, stdout, stderr, processes of its group alive 5 s after it exited)."""
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=ENV, cwd=cwd,
                            start_new_session=True)
    pgid = proc.pid
    try:
        deadline = time.time() + timeout_s
        while len(group_members(pgid)) < 1 + workers and proc.poll() is None and time.time() < deadline:
            time.sleep(0.1)
        assert proc.poll() is None, f"{cmd} ended before it had its workers: {proc.communicate()}"
        assert len(group_members(pgid)) >= 1 + workers, f"{cmd}: no {workers} workers in {timeout_s} s"
        time.sleep(settle_s)
        assert proc.poll() is None, "the command finished before it could be terminated: make it longer"
        os.kill(proc.pid, signal.SIGTERM)
        rc = proc.wait(timeout=60)
        time.sleep(5.0)
        alive = group_members(pgid)
        out, err = proc.communicate(timeout=10)  # returns: nobody holds the pipes any more
    finally:
        for pid in group_members(pgid):  # leave nothing behind, even when the test fails
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    return rc, out, err, alive


def assert_terminated(rc, err, alive, prog):
    assert rc == 143, err
    assert err.count(f"{prog}: terminated") == 1 and "Traceback" not in err, err
    assert not [ln for ln in err.splitlines() if "resource_tracker" in ln or "leaked" in ln], err
    assert alive == [], f"still alive 5 s after exit: {alive}"


def hidden_or_partial(folder):
    return [p for p in Path(folder).rglob("*") if p.name.startswith(".") or ".tmp" in p.name
            or ".partial" in p.name]


@pytest.mark.slow
def test_sigterm_ends_a_study_and_its_pool(tmp_path):
    out = tmp_path / "out"
    rc, _, err, alive = terminate_when_busy([sys.executable, "-m", "qzs_drake.study", "seed-000-tolerance", "--out",
                                             str(out), "--workers", "2", "--no-plots"], tmp_path, workers=2)
    assert_terminated(rc, err, alive, "python -m qzs_drake.study")
    assert "rerun the same command to resume" in err
    assert not (out / "results.csv").exists() and not (out / "summary.json").exists()
    for entry in out.glob("cache/*/*.json"):  # every cache entry written is whole
        json.loads(entry.read_text())
    assert not hidden_or_partial(out)


@pytest.mark.slow
def test_sigterm_ends_a_comparison_and_its_pool(tmp_path):
    rc, _, err, alive = terminate_when_busy([sys.executable, "-m", "qzs_drake.compare", "traditional", "dmax",
                                             "--jobs", "2", "--out", "plots", "--json", "t.json"], tmp_path,
                                            workers=2, settle_s=4.0)
    assert_terminated(rc, err, alive, "python -m qzs_drake.compare")
    assert sorted(p.name for p in tmp_path.iterdir()) == []  # no t.json, no plots folder, no temporaries


@pytest.mark.slow
def test_sigterm_ends_a_calibration_and_its_pool(tmp_path):
    sys.path.insert(0, str(ROOT / "tests"))
    from test_calibration_measurement import write_small

    meas = write_small(tmp_path / "m")
    rc, _, err, alive = terminate_when_busy([sys.executable, "-m", "qzs_drake.calibrate", str(meas), "--out",
                                             str(tmp_path / "out"), "--jobs", "2"], tmp_path, workers=2,
                                            settle_s=1.0)
    assert_terminated(rc, err, alive, "python -m qzs_drake.calibrate")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m"]  # nothing written beside the measurement


@pytest.mark.slow
def test_ctrl_c_ends_a_study_and_its_pool_quietly(tmp_path):
    """Ctrl-C from a terminal (SIGINT to the whole group): one line, exit 130, the workers end;
    sent while the workers are still importing (before their initializer runs), too."""
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "qzs_drake.study", "seed-000-tolerance", "--out", str(out),
                             "--workers", "2", "--no-plots"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, env=ENV, cwd=tmp_path, start_new_session=True)
    try:
        deadline = time.time() + 240
        while len(group_members(proc.pid)) < 3 and time.time() < deadline and proc.poll() is None:
            time.sleep(0.05)
        time.sleep(0.3)  # the workers are importing Drake
        os.killpg(proc.pid, signal.SIGINT)
        rc = proc.wait(timeout=60)
        time.sleep(5.0)
        alive = group_members(proc.pid)
        _, err = proc.communicate(timeout=10)
    finally:
        for pid in group_members(proc.pid):
            os.kill(pid, signal.SIGKILL)
    assert rc == 130, err
    assert err.count("python -m qzs_drake.study: interrupted") == 1 and "Traceback" not in err, err
    assert alive == []
