"""The examples in the public API's docstrings run and print what they say (issue 11 point 12)."""

import doctest
import importlib

import pytest

MODULES = [
    "qzs_drake.physics.coned_disk",
    "qzs_drake.physics.disk_stack",
    "qzs_drake.physics.two_disk_node",
    "qzs_drake.analyses.linearization",
    "qzs_drake.analyses.iso2631",
    "qzs_drake.analyses.synthetic.effects",
    "qzs_drake",
    "qzs_drake.schemas",
    "qzs_drake.json_data",
    "qzs_drake.params.loading",
    "qzs_drake.params.disk_stack_params",
    "qzs_drake.params.quarter_car_params",
    "qzs_drake.params.calibrated_model",
    "qzs_drake.diagrams.rig",
    "qzs_drake.analyses.rig_harmonic",
    "qzs_drake.elements",
    "qzs_drake.params.model",
    "qzs_drake.params.model_file",
    "qzs_drake.diagrams.quarter_car",
    "qzs_drake.diagrams.simulation",
    "qzs_drake.analyses.stepped_sine",
    "qzs_drake.analyses.hbm.branches",
    "qzs_drake.analyses.hbm.sweep",
    "qzs_drake.analyses.hbm.backbone",
    "qzs_drake.analyses.hbm.models",
    "qzs_drake.analyses.quarter_car_comparison",
    "qzs_drake.analyses.study.spec",
    "qzs_drake.analyses.study.runner",
    "qzs_drake.apps.cli",
]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    result = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert result.attempted > 0, f"{name}: no examples"
    assert result.failed == 0
