"""A pytest plugin (entry point ``pytest11``: ``aprim``) for property tests of your missions.

Fixtures:

* ``aprim_load(path)`` — load a mission file (a bad file fails the test with the one-line error);
* ``aprim_campaign(mission, runs=None, **options)`` — run a campaign (seed and default run count
  from ``--aprim-seed`` / ``--aprim-runs``) and return its
  :class:`~campaigns.summary.CampaignResult`;
* ``aprim_assert_clean(result)`` — fail the test with the campaign's summary (shrunk failures
  and their replay commands included) unless every run ended in GOAL or GIVEUP.

The strategies are in :mod:`aprim.testing.strategies` (``missions()``, ``fault_plans(mission)``)::

    def test_my_mission(aprim_load, aprim_campaign, aprim_assert_clean):
        result = aprim_campaign(aprim_load("missions/fetch.yaml"), runs=2000)
        aprim_assert_clean(result)
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

__all__ = ["pytest_addoption", "aprim_assert_clean", "aprim_campaign", "aprim_load"]


def pytest_addoption(parser: pytest.Parser) -> None:
    group = parser.getgroup("aprim", "aprim mission campaigns")
    group.addoption("--aprim-seed", type=int, default=0, help="campaign seed (default 0)")
    group.addoption("--aprim-runs", type=int, default=1000,
                    help="runs per campaign when a test does not say (default 1000)")


@pytest.fixture()
def aprim_load() -> Callable[[str | Path], Any]:
    from spec.errors import SpecError
    from spec.loader import load_mission

    def load(path: str | Path) -> Any:
        try:
            return load_mission(path)
        except SpecError as exc:
            pytest.fail(exc.one_line(), pytrace=False)

    return load


@pytest.fixture()
def aprim_campaign(request: pytest.FixtureRequest) -> Callable[..., Any]:
    from backends.abstract_campaign import run_campaign

    seed = int(request.config.getoption("--aprim-seed"))
    default_runs = int(request.config.getoption("--aprim-runs"))

    def campaign(mission: Any, runs: int | None = None, **options: Any) -> Any:
        options.setdefault("seed", seed)
        return run_campaign(mission, default_runs if runs is None else runs, **options)

    return campaign


@pytest.fixture()
def aprim_assert_clean() -> Callable[[Any], None]:
    def check(result: Any) -> None:
        if result.refused or result.violations:
            pytest.fail(result.summary_text(), pytrace=False)

    return check
