"""Plotting lives in the library (qzs_drake.plotting), draws into the axes it is given and
returns them; no library code sets a matplotlib backend (issue 11 point 1)."""

from pathlib import Path

import qzs_drake
from qzs_drake.plotting.figures import new_axes
from qzs_drake.plotting.frequency_response import plot_sweep
from qzs_drake.plotting.ride import plot_time_histories


def test_no_library_code_sets_a_backend_or_uses_pyplot():
    """No module sets a backend; pyplot is imported in one place only: ``pyplot_axes``, the Axes a
    result's ``.plot()`` draws on when it is given none (issue 18 item 14), inside that call."""
    root = Path(qzs_drake.__file__).parent
    assert [str(p.relative_to(root)) for p in root.rglob("*.py") if "matplotlib.use(" in p.read_text()] == []
    users = [str(p.relative_to(root)) for p in root.rglob("*.py") if "import matplotlib.pyplot" in p.read_text()]
    assert users == ["plotting/figures.py"]
    source = (root / "plotting" / "figures.py").read_text()
    body = source.split("def pyplot_axes(", 1)[1].split("\ndef ", 1)[0]
    assert source.count("import matplotlib.pyplot") == 1 and "import matplotlib.pyplot" in body


def test_plots_draw_into_the_given_axes_and_return_them():
    doc = {"rows": [{"frequency_hz": f, "direction": "up", "periodic_at_forcing_period": f != 6.0,
                     "warnings": ["stack in tension"] if f == 8.0 else [],
                     "transmissibility_db": {"first_harmonic": -f, "peak_to_peak": -f + 1, "rms": -f + 0.5}}
                    for f in (4.0, 6.0, 8.0)],
           "model": {"name": "x", "mass_kg": 1.0, "c_n_s_per_mm": 0.1, "mu": 0.0},
           "excitation": {"amplitude_mm_pk_pk": 0.5}}
    fig, ax = new_axes()
    assert plot_sweep(doc, ax=ax) is ax
    labels = [line.get_label() for line in ax.get_lines()]
    # the mark names its cause (issue 18 item 2): "stack in tension" is the mass lifting off the stack
    assert "outside the model's range: stack lift-off" in labels and "not periodic at f" in labels
    fig, axes = new_axes(3, 1)
    h = {"t_s": [0, 1], "a_s_m_s2": [0, 1], "a_u_m_s2": [1, 0], "travel_m": [0, 0.01]}
    out = plot_time_histories({"m": h}, "t", axes=axes, marks={"m": " [!]"})
    assert list(out) == list(axes) and axes[2].get_lines()[0].get_label() == "m [!]"
