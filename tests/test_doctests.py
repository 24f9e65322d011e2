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
]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    result = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert result.attempted > 0, f"{name}: no examples"
    assert result.failed == 0
