"""Issue 18 item 14: a result's ``.plot()`` without ``ax`` draws on pyplot's current figure (as pandas and
python-control do), so Jupyter shows it; the library sets no backend and imports pyplot only in such a call.

Run in a fresh interpreter (MPLBACKEND=Agg, no pyplot state from other tests)."""

import json
import os
import subprocess
import sys
import textwrap

import pytest

SCRIPT = textwrap.dedent(r'''
    import json, sys
    import matplotlib
    from matplotlib.figure import Figure

    from qzs_drake.analyses.calibration.result import CalibrationResult
    from qzs_drake.analyses.hbm.sweep import hbm_frequency_response, hbm_sweep_rows
    from qzs_drake.analyses.linearization import linearize_disk_stack
    from qzs_drake.analyses.rig_harmonic import harmonic_rig
    from qzs_drake.analyses.ride_metrics import bump_test
    from qzs_drake.analyses.stepped_sine import SweepSettings, stepped_sine_sweep
    from qzs_drake.params.model_file import load_model

    out = {"pyplot_at_import": "matplotlib.pyplot" in sys.modules, "backend_at_import": matplotlib.get_backend()}
    seed = load_model("seed-000", mass_kg=11.2, c_n_s_per_m=200.0)
    report = {"runs": [{"file": "a.csv", "error_before_db": 2.0, "error_after_db": 0.1, "frequency_hz": 8.0}]}
    results = {
        "SweepResult": lambda: stepped_sine_sweep(harmonic_rig(seed), [8.0], 0.25e-3, "up",
                                                  SweepSettings(settle_periods=2, record_periods=2)),
        "SweepRows": lambda: hbm_sweep_rows(seed, [8.0], 0.25e-3, "up", n_harmonics=3),
        "FrequencyResponse": lambda: hbm_frequency_response(seed, [6.0, 10.0], 0.25e-3, 3),
        "BumpResult": lambda: bump_test(load_model("traditional"), 0.02, duration_s=2.0),
        "CalibrationResult": lambda: CalibrationResult(report),
        "StateSpaceModel": lambda: linearize_disk_stack(seed).state_space,
    }
    if "--comparison" in sys.argv:
        from qzs_drake.analyses.quarter_car_comparison import compare_models
        from qzs_drake.apps.compare import prepare

        _, settings, models = prepare(["traditional", "dmax", "--amplitudes-mm", "5", "--n-frequencies", "2",
                                       "--f-min-hz", "1", "--f-max-hz", "3", "--direction", "up", "--roads",
                                       "iso_E_15mps", "--road-length-m", "80", "--jobs", "1", "--no-plots"])
        results["ComparisonResult"] = lambda: compare_models(models, settings, jobs=1)
    built = {name: make() for name, make in results.items()}
    built["RideRecord"] = built["BumpResult"].record
    # with axes given: no pyplot
    for name, result in built.items():
        if name in ("RideRecord", "BumpResult"):
            result.plot(Figure().subplots(3, 1))
        else:
            result.plot(ax=Figure().add_subplot())
    out["pyplot_after_given_axes"] = "matplotlib.pyplot" in sys.modules
    for name, result in built.items():
        import matplotlib.pyplot as plt
        plt.close("all")
        drawn = result.plot()
        axes = list(drawn) if isinstance(drawn, (tuple, list)) or hasattr(drawn, "__len__") else [drawn]
        axes = [a for a in axes if a is not None]
        fig = plt.gcf()
        out[name] = {"figures": len(plt.get_fignums()), "on_current_figure": all(a.figure is fig for a in axes),
                     "axes_in_figure": all(a in fig.axes for a in axes),
                     "lines": sum(len(a.get_lines()) + len(a.collections) for a in fig.axes)}
    out["backend_after"] = matplotlib.get_backend()
    print(json.dumps(out))
''')


def _run(*args):
    env = dict(os.environ, MPLBACKEND="Agg")
    proc = subprocess.run([sys.executable, "-c", SCRIPT, *args], capture_output=True, text=True, env=env,
                          timeout=900)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return json.loads(proc.stdout.strip().splitlines()[-1])


def _check(out, names):
    assert out["pyplot_at_import"] is False  # the library does not import pyplot
    assert out["pyplot_after_given_axes"] is False  # nor when it is given axes
    assert out["backend_after"].lower() == "agg"  # the environment's choice, untouched
    for name in names:
        got = out[name]
        assert got["figures"] == 1, (name, got)  # pyplot's current figure holds the drawing (Jupyter shows it)
        assert got["on_current_figure"] and got["axes_in_figure"] and got["lines"] > 0, (name, got)


def test_every_result_plot_draws_on_the_current_figure():
    _check(_run(), ["SweepResult", "SweepRows", "FrequencyResponse", "RideRecord", "BumpResult",
                    "CalibrationResult", "StateSpaceModel"])


@pytest.mark.slow
def test_the_comparison_plot_draws_on_the_current_figure():
    _check(_run("--comparison"), ["ComparisonResult"])


def test_pyplot_axes_reuses_an_empty_current_figure_and_keeps_a_used_one():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from qzs_drake.plotting.figures import pyplot_axes

    plt.close("all")
    try:
        fig = plt.figure()
        axes = pyplot_axes(3, 1, sharex=True)
        assert all(a.figure is fig for a in axes) and len(plt.get_fignums()) == 1
        again = pyplot_axes(3, 1, sharex=True)  # the current figure is in use: a new one
        assert again[0].figure is not fig and len(plt.get_fignums()) == 2
        assert pyplot_axes() is plt.gca()
    finally:
        plt.close("all")


def test_pyplot_is_imported_in_one_place_and_no_backend_is_set():
    """The one home of pyplot in the library: ``plotting.figures.pyplot_axes`` (a call without Axes);
    ``matplotlib.use`` nowhere."""
    from pathlib import Path

    import qzs_drake

    root = Path(qzs_drake.__file__).parent
    uses = [str(p.relative_to(root)) for p in root.rglob("*.py") if "matplotlib.use(" in p.read_text()]
    pyplot = sorted(str(p.relative_to(root)) for p in root.rglob("*.py") if "import matplotlib.pyplot" in p.read_text())
    assert uses == [] and pyplot == ["plotting/figures.py"]
