"""qzs_drake: quasi-zero-stiffness isolators and suspensions on Drake.

Layers (data flows one way, top to bottom):

1. ``qzs_drake.physics``   pure functions of springs, stacks and roads (SI units)
2. ``qzs_drake.systems``   Drake LeafSystems (TemplateSystem: float and AutoDiffXd)
3. ``qzs_drake.diagrams``  builder functions that wire systems and loggers
4. ``qzs_drake.analyses``  linearisation, frequency response, metrics, calibration
5. ``qzs_drake.apps``      the ``python -m qzs_drake.<command>`` programs

Parameter sets are JSON data files in ``qzs_drake/params``.
"""

__version__ = "0.1.0"
