"""The HAL's documented examples run (its docstrings' doctests)."""

from __future__ import annotations

import doctest
import importlib

import pytest


@pytest.mark.parametrize("module", ["hal.clock", "hal.asr.grammar", "hal.asr.phrases", "hal.tts", "hal.drawing",
                                    "hal.capabilities", "hal.camera"])
def test_the_documented_examples_run(module: str) -> None:
    result = doctest.testmod(importlib.import_module(module))
    assert result.failed == 0
