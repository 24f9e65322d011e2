"""Bode plot of a linear model (:class:`qzs_drake.analyses.linearization.StateSpaceModel`),
optionally overlaid on a measured or simulated transmissibility.

Library code: draws on the axes it is given (or new ones on a Figure made without pyplot), returns them,
never selects a backend.
"""

from __future__ import annotations

import numpy as np

from qzs_drake.plotting.figures import new_axes


def plot_bode(model, frequency_hz, *, ax=None, phase_ax=None, input_name: str = "base_displacement",
              output_name: str = "mass_acceleration_m_s2", transmissibility: bool = True,
              overlay_frequency_hz=None, overlay_db=None, overlay_label: str = "measured",
              label: str = "linear model"):
    """Magnitude (dB) and, if ``phase_ax`` is given, phase (deg) of the linear model.

    ``transmissibility=True`` plots mass over base acceleration (``model.transmissibility``);
    otherwise ``model.frequency_response(f, input_name, output_name)``.  ``overlay_*``: a
    measured or simulated curve (Hz, dB; e.g. a stepped-sine sweep's first-harmonic
    transmissibility) drawn as markers on the magnitude axes.  Returns ``(ax, phase_ax)``.
    """
    if ax is None:
        _, ax = new_axes()
    f = np.asarray(frequency_hz, dtype=float)
    G = model.transmissibility(f) if transmissibility else model.frequency_response(f, input_name, output_name)
    ax.semilogx(f, 20.0 * np.log10(np.abs(G)), label=label)
    if overlay_frequency_hz is not None:
        ax.semilogx(np.asarray(overlay_frequency_hz), np.asarray(overlay_db), "o", label=overlay_label)
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("transmissibility (dB)" if transmissibility else f"|{output_name} / {input_name}| (dB)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    if phase_ax is not None:
        phase_ax.semilogx(f, np.degrees(np.unwrap(np.angle(G))), label=label)
        phase_ax.set_xlabel("frequency (Hz)")
        phase_ax.set_ylabel("phase (deg)")
        phase_ax.grid(True, which="both", alpha=0.3)
    return ax, phase_ax
