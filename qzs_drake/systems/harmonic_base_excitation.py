"""A base motion made of several sines: a shaker's fundamental and its harmonic distortion.

    x_b(t) = sum_k A_k sin(w_k t + phi_k)
    v_b(t) = sum_k A_k w_k cos(w_k t + phi_k)
    a_b(t) = -sum_k A_k w_k^2 sin(w_k t + phi_k)

Output ``base_motion`` = [x_b (m), v_b (m/s), a_b (m/s^2)], the exact derivatives of one
another, as every source of ``qzs_drake.systems.base_excitation``.  Built from Drake's C++
``Sine`` (its value and first two derivative ports), a ``Multiplexer`` and a
``MatrixGain`` that sums the components: no Python callback runs in the simulation loop.
"""

from __future__ import annotations

import math

import numpy as np
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import MatrixGain, Multiplexer, Sine

from qzs_drake.params.loading import check_bounds


def HarmonicBaseExcitation(amplitudes_m, frequencies_hz, phases_rad):
    """A Diagram with output ``base_motion`` (see the module docstring).

    ``amplitudes_m`` (0-pk, m, each >= 0), ``frequencies_hz`` (each > 0) and
    ``phases_rad``: one entry per sine component.
    """
    A = [check_bounds(float(a), f"amplitudes_m[{i}]", low=0.0, low_inclusive=True)
         for i, a in enumerate(amplitudes_m)]
    f = [check_bounds(float(v), f"frequencies_hz[{i}]", low=0.0) for i, v in enumerate(frequencies_hz)]
    phi = [check_bounds(float(p), f"phases_rad[{i}]") for i, p in enumerate(phases_rad)]
    if not (len(A) == len(f) == len(phi)) or not A:
        raise ValueError("HarmonicBaseExcitation: give as many amplitudes, frequencies and phases, at least one")
    n = len(A)
    builder = DiagramBuilder()
    sine = builder.AddNamedSystem("sine_components", Sine(np.array(A), 2.0 * math.pi * np.array(f),
                                                          np.array(phi)))
    mux = builder.AddNamedSystem("value_and_derivatives", Multiplexer([n, n, n]))
    for port in range(3):
        builder.Connect(sine.get_output_port(port), mux.get_input_port(port))
    total = np.kron(np.eye(3), np.ones((1, n)))  # [sum x_k, sum v_k, sum a_k]
    gain = builder.AddNamedSystem("sum_of_components", MatrixGain(total))
    builder.Connect(mux.get_output_port(0), gain.get_input_port())
    builder.ExportOutput(gain.get_output_port(), "base_motion")
    diagram = builder.Build()
    diagram.set_name("harmonic_base_excitation")
    return diagram
