"""One error policy for every command (issue 8): exit 0 done, 2 bad input or output path
(named), 3 computation failed (what, where, time, state), 130 interrupted with one line; no
tracebacks unless --debug.  Each defect of issue 8 points 6, 7 and 9 is reproduced here."""

import json
import os
import signal
import subprocess
import sys
import time

import pytest

from qzs_drake.apps import compare, linearize, sweep
from qzs_drake.apps.cli import add_common_flags, finite_float, run_command
from qzs_drake.errors import ComputationError, InputError

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ENV = dict(os.environ, PYTHONPATH=ROOT + os.pathsep + os.environ.get("PYTHONPATH", ""), MPLBACKEND="Agg")


# ------------------------------------------------------------------ the runner
def _raiser(exc):
    def main_fn(argv):
        raise exc
    return main_fn


@pytest.mark.parametrize("exc, code, text", [
    (InputError("--mass-kg: must be > 0"), 2, "error: --mass-kg: must be > 0"),
    (ComputationError("sweep at 10 Hz: gave up at t = 0.5 s"), 3, "error: sweep at 10 Hz: gave up at t = 0.5 s"),
    (KeyboardInterrupt(), 130, "prog: interrupted"),
    (ZeroDivisionError("boom"), 3, "internal error: ZeroDivisionError: boom"),
])
def test_runner_maps_every_outcome_to_its_exit_code_without_a_traceback(exc, code, text, capsys):
    assert run_command(_raiser(exc), [], prog="prog") == code
    err = capsys.readouterr().err
    assert text in err and "Traceback" not in err and len(err.strip().splitlines()) == 1


def test_debug_flag_shows_the_traceback(capsys):
    assert run_command(_raiser(ZeroDivisionError("boom")), ["--debug"], prog="prog") == 3
    assert "Traceback" in capsys.readouterr().err


def test_finite_float_refuses_nan_inf_and_bounds_naming_the_flag(capsys):
    import argparse

    p = add_common_flags(argparse.ArgumentParser(prog="prog"))
    p.add_argument("--x", type=finite_float(low=0.0))
    for bad in ("inf", "nan", "-1", "0", "abc", "1e400"):
        assert run_command(lambda argv: p.parse_args(argv) and 0, ["--x", bad], prog="prog") == 2
        assert "argument --x" in capsys.readouterr().err
    assert p.parse_args(["--x", "2.5"]).x == 2.5


def test_qzs_dispatches_to_every_command(capsys):
    from qzs_drake.apps import qzs

    assert qzs.main(["linearize", "seed-000", "--json", "-"]) == 0
    assert json.loads(capsys.readouterr().out)["tangent_stiffness_n_per_mm"] > 0
    assert qzs.main(["frobnicate"]) == 2 and "unknown command 'frobnicate'" in capsys.readouterr().err
    assert qzs.main(["--version"]) == 0 and capsys.readouterr().out.startswith("qzs_drake ")
    assert linearize.main(["--version"]) == 0 and "qzs_drake" in capsys.readouterr().out
    for name in qzs.COMMANDS:
        assert qzs.main([name, "--help"]) == 0
        assert "example:" in capsys.readouterr().out


# ------------------------------------------------- issue 8 point 7: no tracebacks
@pytest.mark.parametrize("app, argv, code, match", [
    (linearize, ["seed-000", "--mass-kg", "1000"], 2, "--mass-kg 1000: the stack cannot carry 1000 kg"),
    (linearize, ["seed-000", "--equilibrium", "foo"], 2, "--equilibrium: lowest, highest or an integer"),
    (linearize, ["seed-000", "--equilibrium", "5"], 2, "--equilibrium 5"),
    (linearize, ["seed-000", "--mu", "inf"], 2, "argument --mu"),
    (sweep, ["seed-000", "--equilibrium", "7", "--freqs-hz", "10"], 2, "--equilibrium 7"),
    (sweep, ["seed-000", "--freqs-hz", "10", "--max-step-s", "inf"], 2, "argument --max-step-s"),
    (sweep, ["seed-000", "--mass-kg", "500", "--freqs-hz", "10"], 2, "seed-000.json: --mass-kg 500"),
    (sweep, ["seed-000", "--freqs-hz", "4:26:0.0001"], 2, "--freqs-hz: '4:26:0.0001' expands to 220001"),
    (sweep, ["seed-000", "--freqs-hz", "4:26:0.0005"], 2, "pass --yes"),
    (compare, ["traditional", "dmax", "--f-max-hz", "inf"], 2, "argument --f-max-hz"),
    (compare, ["traditional", "dmax", "--bump-amplitude-mm", "inf"], 2, "argument --bump-amplitude-mm"),
    (compare, ["traditional", "dmax", "--road-length-m", "inf"], 2, "argument --road-length-m"),
    (compare, ["traditional", "--amplitudes-mm", "1e6"], 2, "argument --amplitudes-mm"),
])
def test_bad_requests_exit_2_naming_the_culprit(app, argv, code, match, capsys):
    assert app.main(argv + ["--quiet"] if app is not linearize else argv) == code
    err = capsys.readouterr().err
    assert match in err, err
    assert "Traceback" not in err


def test_a_simulation_that_cannot_go_on_exits_3_with_time_and_state(capsys):
    # issue 8 point 6: --mass-kg 1e-6 ran past 120 s; now the budget stops it
    t0 = time.perf_counter()
    assert sweep.main(["seed-000", "--mass-kg", "1e-6", "--freqs-hz", "10", "--quiet"]) == 3
    err = capsys.readouterr().err
    assert time.perf_counter() - t0 < 60
    assert "up sweep at 10 Hz" in err and "gave up at t = " in err and "state [" in err
    assert "Traceback" not in err and "RuntimeWarning" not in err


def test_every_command_exits_2_without_a_traceback_as_a_process():
    for module, args in (("qzs_drake.sweep", ["seed-000", "--freqs-hz", "10", "--max-step-s", "inf"]),
                         ("qzs_drake.linearize", ["seed-000", "--equilibrium", "5"]),
                         ("qzs_drake.compare", ["traditional", "--road-length-m", "inf"]),
                         ("qzs_drake.calibrate", ["no-such-folder", "--out", "x"])):
        done = subprocess.run([sys.executable, "-m", module, *args], capture_output=True, text=True, env=ENV,
                              timeout=120)
        assert done.returncode == 2, (module, done.stderr)
        assert "Traceback" not in done.stderr and "error:" in done.stderr


# --------------------------------------------------------------- Ctrl-C (point 9)
def _interrupt_after(cmd, ready, tmp_path, settle_s=0.0):
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=ENV,
                            cwd=tmp_path, start_new_session=True)
    err = ""
    deadline = time.time() + 120
    while ready not in err and time.time() < deadline:
        ch = proc.stderr.read(1)
        if not ch:
            break
        err += ch
    time.sleep(settle_s)
    os.killpg(proc.pid, signal.SIGINT)  # as the terminal does: to the whole process group
    out, rest = proc.communicate(timeout=120)
    return proc.returncode, out, err + rest


def test_ctrl_c_in_a_sweep_keeps_the_finished_rows(tmp_path):
    rc, out, err = _interrupt_after([sys.executable, "-m", "qzs_drake.sweep", "seed-000", "--freqs-hz", "4:26:0.5",
                                     "--json", "rows.json"], "[  2/", tmp_path)
    assert rc == 130, err
    assert err.count("interrupted") == 1 and "Traceback" not in err
    doc = json.loads((tmp_path / "rows.json").read_text())
    assert doc["complete"] is False and len(doc["rows"]) >= 2
    assert [r["frequency_hz"] for r in doc["rows"]][:2] == [4.0, 4.5]
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # no temporaries left


def test_ctrl_c_in_compare_with_two_jobs_prints_one_line(tmp_path):
    rc, out, err = _interrupt_after([sys.executable, "-m", "qzs_drake.compare", "traditional", "dmax", "--jobs", "2",
                                     "--out", "plots", "--json", "t.json"], "process(es)", tmp_path, settle_s=4.0)
    assert rc == 130, err
    assert "Traceback" not in err and err.count("interrupted") == 1
    assert not (tmp_path / "t.json").exists() and not (tmp_path / "plots").exists()


def test_ctrl_c_in_calibrate_with_two_jobs_prints_one_line_and_writes_nothing(tmp_path):
    from test_calibration_measurement import write_small

    meas = write_small(tmp_path / "m")
    rc, out, err = _interrupt_after([sys.executable, "-m", "qzs_drake.calibrate", str(meas), "--out",
                                     str(tmp_path / "out"), "--jobs", "2"], "selecting effects", tmp_path,
                                    settle_s=1.0)
    assert rc == 130, err
    assert "Traceback" not in err and err.count("interrupted") == 1
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m"]


def test_library_is_silent_and_verbose_flags_show_its_log(capsys):
    from qzs_drake.analyses.rig_harmonic import harmonic_rig
    from qzs_drake.analyses.stepped_sine import SweepSettings, stepped_sine_sweep
    from qzs_drake.params.model_file import load_model

    short = SweepSettings(settle_periods=2, record_periods=4, max_periods=10)
    stepped_sine_sweep(harmonic_rig(load_model("seed-000")), [20.0], 0.25e-3, settings=short)
    assert capsys.readouterr() == ("", "")
    assert sweep.main(["seed-000", "--freqs-hz", "20", "--settle-periods", "2", "--record-periods", "4",
                       "--max-periods", "10", "-q", "-vv"]) == 0
    assert "qzs_drake.analyses.stepped_sine: up 20 Hz: T1" in capsys.readouterr().err


def test_wall_budget_stops_a_sweep_and_keeps_its_rows(tmp_path, capsys):
    out = tmp_path / "rows.json"
    assert sweep.main(["seed-000", "--freqs-hz", "4:26:0.5", "--max-wall-s", "1.5", "--json", str(out), "-q"]) == 3
    err = capsys.readouterr().err
    assert "wall-clock budget of 1.5 s used up" in err and "gave up at t = " in err and "Traceback" not in err
    doc = json.loads(out.read_text())
    assert doc["complete"] is False and 1 <= len(doc["rows"]) < 45


# --------------------------------------------------------------- SIGTERM and warnings (issue 18 points 5, 9)
def test_sigterm_is_handled_like_ctrl_c_with_exit_143(capsys):
    def body(argv):
        os.kill(os.getpid(), signal.SIGTERM)
        time.sleep(5.0)  # the handler interrupts this at once
        return 0

    before = signal.getsignal(signal.SIGTERM)
    t0 = time.perf_counter()
    assert run_command(body, [], prog="demo") == 143
    assert time.perf_counter() - t0 < 4.0
    assert capsys.readouterr().err == "demo: terminated\n"
    assert signal.getsignal(signal.SIGTERM) is before  # the caller's handler is back


def test_an_interrupt_note_is_part_of_the_one_line(capsys):
    def body(argv):
        exc = KeyboardInterrupt()
        exc.add_note("rerun to resume")
        raise exc

    assert run_command(body, [], prog="demo") == 130
    assert capsys.readouterr().err == "demo: interrupted; rerun to resume\n"


def test_warnings_print_once_each_as_prog_warning(capsys):
    import warnings

    def body(argv):
        for _ in range(3):
            warnings.warn("n = 16 is too small")
        warnings.warn("another thing", UserWarning)
        return 0

    assert run_command(body, [], prog="demo") == 0
    err = capsys.readouterr().err
    assert err.splitlines() == ["demo: warning: n = 16 is too small", "demo: warning: another thing"], err
    assert run_command(body, [], prog="demo") == 0  # a second run shows them again, once each
    assert capsys.readouterr().err.count("demo: warning: n = 16 is too small") == 1


def test_a_warning_raised_in_a_loop_is_shown_a_few_times_then_counted(capsys):
    import warnings

    def body(argv):
        for k in range(10):
            warnings.warn(f"deflection[{k}] out of range")
        return 0

    assert run_command(body, [], prog="demo") == 0
    lines = capsys.readouterr().err.splitlines()
    assert lines[:3] == [f"demo: warning: deflection[{k}] out of range" for k in range(3)]
    assert len(lines) == 4 and lines[3].startswith("demo: warning: and 7 more UserWarning like the last from ")
    assert run_command(body, ["--debug"], prog="demo") == 0  # --debug: all of them, with where they came from
    lines = capsys.readouterr().err.splitlines()
    assert len(lines) == 10 and all("(UserWarning at " in ln for ln in lines)
