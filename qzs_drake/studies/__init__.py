"""Shipped study files (schema qzs-study/1), found by name: ``python -m qzs_drake.study NAME``.
See ``qzs_drake.analyses.study.spec`` for the format."""
