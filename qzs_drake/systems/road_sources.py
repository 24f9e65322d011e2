"""Drake sources for road profiles.  Every one has the output port ``"road"``:

    [z_r (m), z_r' (m/s)]  -- the ground under the tyre and its rate, upward.

* :func:`make_road_source` (any ``RoadProfile`` of ``qzs_drake.physics.road_profiles``):
  Drake's C++ ``TrajectorySource`` on a cubic Hermite spline through samples of z and z'
  (exact derivatives), so no Python runs per step.  The bump is exactly piecewise cubic
  and is represented exactly by its knots.  z' is the spline's own derivative, so the two
  outputs are consistent.  After the record the road holds its last height (zero rate).
* :func:`make_harmonic_road_source`: the lead's ``SineBaseExcitation`` (whose amplitude and
  frequency are numeric parameters a sweep can change in a context) with its first two
  outputs selected by a C++ ``MatrixGain``.

Both are small Diagrams, named, exporting ``road``; TrajectorySource and MatrixGain
convert to AutoDiffXd.
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import MatrixGain, TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from qzs_drake.physics.road_profiles import BumpRoad, RoadProfile
from qzs_drake.systems.base_excitation import SineBaseExcitation

ROAD_PORT = "road"


def road_trajectory(profile: RoadProfile, dt_s: float | None = None, duration_s: float | None = None):
    """Cubic Hermite ``PiecewisePolynomial`` of z_r(t) (m) through exact samples of z and z'."""
    if isinstance(profile, BumpRoad) and dt_s is None:
        t, z, zd = profile.knots()
    else:
        t, z, zd = profile.sample(dt_s, duration_s)
    return PiecewisePolynomial.CubicHermite(np.asarray(t), np.asarray(z)[None, :], np.asarray(zd)[None, :])


def make_road_source(profile: RoadProfile, dt_s: float | None = None, duration_s: float | None = None,
                     name: str = "road_source"):
    """A Diagram with output ``road`` = [z_r, z_r'] playing ``profile`` (C++ at run time)."""
    if not isinstance(profile, RoadProfile):
        raise TypeError(f"make_road_source: profile must be a RoadProfile, got {type(profile).__name__}")
    builder = DiagramBuilder()
    traj = builder.AddNamedSystem("trajectory", TrajectorySource(road_trajectory(profile, dt_s, duration_s),
                                                                  output_derivative_order=1))
    builder.ExportOutput(traj.get_output_port(0), ROAD_PORT)
    diagram = builder.Build()
    diagram.set_name(name)
    return diagram


def make_harmonic_road_source(amplitude_m: float = 0.0, frequency_hz: float = 1.0, phase_rad: float = 0.0,
                              name: str = "road_source"):
    """A Diagram with output ``road`` = [A sin(2 pi f t + phi), its rate].

    ``harmonic_road_sine(diagram)`` is the inner ``SineBaseExcitation``:
    ``harmonic_road_sine(diagram).set_sine(root_context, amplitude_m=..., frequency_hz=...)``
    changes the road in a context.
    """
    builder = DiagramBuilder()
    sine = builder.AddNamedSystem("sine", SineBaseExcitation(amplitude_m, frequency_hz, phase_rad))
    select = builder.AddNamedSystem("select_position_velocity", MatrixGain(np.eye(2, 3)))
    builder.Connect(sine.GetOutputPort("base_motion"), select.get_input_port())
    builder.ExportOutput(select.get_output_port(), ROAD_PORT)
    diagram = builder.Build()
    diagram.set_name(name)
    return diagram


def harmonic_road_sine(source_diagram):
    """The ``SineBaseExcitation`` inside a ``make_harmonic_road_source`` diagram."""
    return source_diagram.GetSubsystemByName("sine")
