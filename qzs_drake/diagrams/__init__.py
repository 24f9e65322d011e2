"""Diagram builders: the Drake ``Diagram`` of each rig, wired from the systems layer.

``disk_stack.build_disk_stack_diagram`` (the base-excited disk-stack isolator),
``quarter_car.build_quarter_car_diagram`` / ``build_hub_driven_diagram`` (the quarter cars),
``simulation.make_simulator`` (integrator defaults and budgets) and ``render`` (Graphviz
SVG).  The top-level ``diagrams/`` folder of the repository holds the rendered diagrams and
the ``render_<name>.py`` scripts that draw them from these builders.
"""
