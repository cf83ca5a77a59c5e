"""Two tiers for one property test: a few examples in ``make test-fast``, the full count in
``make test`` (the slow tier), so that the fast tier stays short and no coverage is lost.

    @pytest.mark.parametrize("examples", examples(fast=40, full=500))
    def test_z3_agrees_with_explicit(examples: int) -> None:
        @settings(max_examples=examples, derandomize=True, database=None, deadline=None)
        @given(missions(max_rows=5))
        def agree(mission: Mission) -> None: ...
        agree()

The ids are ``[fast]`` and ``[full]``; the full one carries ``@pytest.mark.slow``.
"""

from __future__ import annotations

from typing import Any

import pytest

__all__ = ["examples"]


def examples(fast: int, full: int) -> list[Any]:
    """The ``examples`` parameters of a two-tier property test."""
    return [pytest.param(fast, id="fast"),
            pytest.param(full, id="full", marks=pytest.mark.slow)]
