"""The examples in the public API's docstrings run and give what they say (numpydoc habit)."""

import doctest
import importlib

import pytest

MODULES = [
    "spindlecosim.models.bearing.quasistatic",
    "spindlecosim.models.thermomechanics",
    "spindlecosim.orchestrator.config.schema",
    "spindlecosim.orchestrator.analysis.spectra",
    "spindlecosim.orchestrator.analysis.poincare",
    "spindlecosim.orchestrator.analysis.classification",
]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples_run(name):
    result = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert result.attempted > 0, f"{name} has no examples"
    assert result.failed == 0
