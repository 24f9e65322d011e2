"""Elements of a rig: one class per file, found through :mod:`qzs_drake.elements.registry`.

A rig is bodies joined by elements (:mod:`qzs_drake.elements.base` states the conventions:
nodes, compression, force sign, the force law written once for every scalar type).  The
springs: ``disk_stack`` (series coned disks, node solve, seats, lift-off), ``linear_spring``,
``polynomial_spring``, ``oblique_spring`` (seed 001's QZS mechanism), ``end_stops``, ``tyre``.
The dissipative elements: ``viscous``, ``coulomb`` (tanh-smoothed), ``edge_friction``
(DIN EN 16984), ``quadratic_damping``, ``bouc_wen`` (hysteresis, one internal state).  The
sensor terms: ``sensor_gain``, ``sensor_delay``.

>>> from qzs_drake.elements.registry import element_types
>>> "disk_stack" in element_types() and "bouc_wen" in element_types()
True
"""
