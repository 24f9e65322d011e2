"""Diagram builders: the Drake ``Diagram`` of a rig, wired from the systems layer.

``rig.build_rig_diagram`` (any rig from its ``RigModel``: its bodies, its elements, an
excitation source and loggers), ``quarter_car`` (the quarter car's road sources wired to it),
``simulation.make_simulator`` (integrator defaults and budgets) and ``render`` (Graphviz
SVG).  The top-level ``diagrams/`` folder of the repository holds the rendered diagrams and
the ``render_<name>.py`` scripts that draw them from these builders.
"""
