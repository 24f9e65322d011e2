"""``-q`` means one thing for every command (issue 18 item 11): nothing on stdout or stderr but
errors and warnings (and the document asked for with ``--json -``); progress written to a log or a
pipe is whole lines, never run together; ``calibrate``'s bar shows its stage."""

import json
import re
from pathlib import Path

import pytest

DATA = Path(__file__).resolve().parent / "data"
ALLOWED = re.compile(r"(^|: )(warning|error)\b", re.IGNORECASE)


def _only_errors_and_warnings(err: str) -> list:
    """The lines of stderr that are neither a warning nor an error."""
    return [line for line in err.splitlines() if line.strip() and not ALLOWED.search(line)]


def _synthesize_config(tmp_path):
    config = tmp_path / "config.json"
    config.write_text(json.dumps({
        "model": {"mass_kg": 1.0, "spring": {"model": "linear", "k_n_per_mm": 1.19},
                  "declared_damping": {"model": "viscous", "c_n_s_per_mm": 0.1}},
        "runs": {"frequencies_hz": [7.0], "amplitude_mm_pk_pk": 1.0, "record_s": 0.2, "settle_s": 0.1},
        "sample_rate_hz": 1000.0}))
    return config


def _command(name, tmp_path):
    """(main, argv) of a short run of each command, with -q."""
    if name == "sweep":
        from qzs_drake.apps.sweep import main
        return main, ["seed-000", "--freqs-hz", "12", "--settle-periods", "2", "--record-periods", "4", "-q"]
    if name == "frf":
        from qzs_drake.apps.frf import main
        return main, ["seed-000", "--freqs-hz", "6,20", "--direction", "up", "-q"]
    if name == "linearize":
        from qzs_drake.apps.linearize import main
        return main, ["seed-000", "-q"]
    if name == "compare":
        from qzs_drake.apps.compare import main
        return main, ["dmax", "--no-sweep", "--no-roads", "--no-bump", "--no-plots", "--jobs", "1", "-q"]
    if name == "calibrate":
        from qzs_drake.apps.calibrate import main
        return main, [str(DATA / "real" / "friction_damper_static"), "--out", str(tmp_path / "cal"), "--no-plots",
                      "-q"]
    if name == "synthesize":
        from qzs_drake.apps.synthesize import main
        return main, [str(_synthesize_config(tmp_path)), "--out", str(tmp_path / "rig"), "-q"]
    if name == "study":
        from qzs_drake.apps.study import main
        spec = tmp_path / "tiny.json"
        spec.write_text(json.dumps({"schema": "qzs-study/1", "name": "tiny", "model": "seed-000",
                                    "variables": [{"path": "mass_kg", "values": [10.0, 11.0]}],
                                    "sampling": {"method": "grid"}, "outputs": {"statics": {"n_points": 101}}}))
        return main, [str(spec), "--out", str(tmp_path / "st"), "--workers", "1", "--no-plots", "-q"]
    raise KeyError(name)


COMMANDS = ("sweep", "frf", "linearize", "compare", "calibrate", "synthesize", "study")


@pytest.mark.parametrize("name", COMMANDS)
def test_quiet_prints_nothing_but_errors_and_warnings(name, tmp_path, capsys):
    main, argv = _command(name, tmp_path)
    assert main(argv) == 0
    out, err = capsys.readouterr()
    assert out == ""
    assert _only_errors_and_warnings(err) == []


@pytest.mark.parametrize("name", COMMANDS)
def test_quiet_with_json_to_stdout_prints_the_document_alone(name, tmp_path, capsys):
    main, argv = _command(name, tmp_path)
    assert main([*argv, "--json", "-"]) == 0
    out, err = capsys.readouterr()
    json.loads(out)  # the document, nothing around it
    assert _only_errors_and_warnings(err) == []


def test_every_command_has_the_same_quiet_flag():
    import argparse

    from qzs_drake.apps import calibrate, compare, frf, linearize, study, sweep, synthesize
    from qzs_drake.apps.cli import QUIET_HELP

    parsers = {"sweep": sweep.build_parser(), "frf": frf.build_parser(), "linearize": linearize.build_parser(),
               "compare": compare._parser(), "calibrate": calibrate.build_parser(), "study": study.build_parser(),
               "synthesize": synthesize.build_parser()}
    for name, parser in parsers.items():
        action = parser._option_string_actions.get("-q")
        assert isinstance(action, argparse._StoreTrueAction), name
        assert action.option_strings == ["-q", "--quiet"] and action.help.startswith(QUIET_HELP), name


def test_the_quiet_helper_keeps_only_errors_and_warnings(capsys):
    """``quiet_output``: what a command whose own code prints (the study) needs around its body."""
    import sys
    from argparse import Namespace

    from qzs_drake.apps.cli import quiet_output

    def body():
        print("study t: 2 designs (grid) of seed-000 on this process", file=sys.stderr)
        print("prog: warning: n = 16 is too small for Sobol' indices", file=sys.stderr)
        sys.stderr.write("[1/2] 1.00 designs/s")  # a line without its end yet
        sys.stderr.write(", failed 0\n")
        print("study t: 2 designs, {'ok': 2}")

    with quiet_output(Namespace(quiet=True, json=None)):
        body()
    out, err = capsys.readouterr()
    assert out == "" and err == "prog: warning: n = 16 is too small for Sobol' indices\n"
    with quiet_output(Namespace(quiet=True, json="-")):
        print('{"a": 1}')
    assert capsys.readouterr().out == '{"a": 1}\n'
    with quiet_output(Namespace(quiet=False, json=None)):
        body()
    out, err = capsys.readouterr()
    assert "2 designs" in out and err.count("\n") == 3


# ------------------------------------------------------------------ progress in a log
def test_sweep_progress_in_a_log_is_one_whole_line_per_frequency(tmp_path, capsys, monkeypatch):
    from qzs_drake.apps import cli
    from qzs_drake.apps.sweep import main

    monkeypatch.setattr(cli, "_tqdm", lambda: None)
    assert main(["seed-000", "--freqs-hz", "12,14,16", "--settle-periods", "2", "--record-periods", "4",
                 "--json", str(tmp_path / "s.json")]) == 0
    err = capsys.readouterr().err
    assert "\r" not in err
    progress = [line for line in err.splitlines() if line.startswith("[")]
    assert [line.split("]")[0] for line in progress] == ["[  1/3", "[  2/3", "[  3/3"]


def test_progress_lines_are_whole_lines_at_most_every_interval(capsys):
    from qzs_drake.apps.cli import ProgressLines

    lines = ProgressLines(unit="design", desc="study", interval_s=3600.0)
    for done in range(1, 11):
        lines(done, 10, f"failed {done // 5}")
    err = capsys.readouterr().err
    assert err.endswith("\n") and "\r" not in err
    got = err.splitlines()
    assert len(got) == 2  # the first and the last: the interval holds the rest back
    assert got[0].startswith("study: [1/10] failed 0") and got[1].startswith("study: [10/10] failed 2")


def test_progress_reporter_is_a_bar_lines_or_nothing(monkeypatch):
    from argparse import Namespace

    from qzs_drake.apps import cli

    monkeypatch.setattr(cli, "_stderr_is_terminal", lambda: False)
    assert cli.progress_reporter(Namespace(quiet=True, progress=True)) is None
    assert isinstance(cli.progress_reporter(Namespace(quiet=False, progress=False)), cli.ProgressLines)
    monkeypatch.setattr(cli, "_tqdm", lambda: None)
    assert isinstance(cli.progress_reporter(Namespace(quiet=False, progress=True)), cli.ProgressLines)


def test_calibrate_bar_shows_the_stage_it_is_in():
    from qzs_drake.apps.calibrate import _bar_progress

    class FakeBar:
        def __init__(self):
            self.calls = []

        def __call__(self, done, total=None, text=""):
            self.calls.append((done, text))

        def write(self, line):
            pass

    bar = FakeBar()
    progress = _bar_progress(bar)
    for msg in ("[    0.1 s] static test static.csv: fitting the spring's static model",
                "[    0.2 s]   static: 2049 points; declared spring rms residual 7684 N",
                "[    0.9 s] selecting effects (equation error with held-out runs)"):
        progress(msg)
    assert bar.calls == [(1, "static test static.csv: fitting the spring's static model"),
                         (2, "static test static.csv: fitting the spring's static model"),
                         (3, "selecting effects (equation error with held-out runs)")]
