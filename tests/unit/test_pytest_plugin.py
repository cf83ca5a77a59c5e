"""The pytest plugin: fixtures work in a user's test file and report failures readably."""

from __future__ import annotations

from planner_helpers import BOOK, ROOT

pytest_plugins = ["pytester"]

USER_TESTS = f'''
import sys
sys.path.insert(0, {str(ROOT)!r})
from campaigns.fault_plans import Rates
from planner.verification import Verification

def test_clean(aprim_load, aprim_campaign, aprim_assert_clean):
    r = aprim_campaign(aprim_load({str(BOOK)!r}), runs=200, unverified=True)
    assert r.runs == 200 and r.seed == 5
    aprim_assert_clean(r)

def test_refused_is_reported(aprim_load, aprim_campaign, aprim_assert_clean):
    r = aprim_campaign(aprim_load({str(BOOK)!r}), runs=10,
                       verification=Verification(False, False, "not proved: termination"))
    aprim_assert_clean(r)

def test_bad_file(aprim_load, tmp_path):
    p = tmp_path / "m.yaml"
    p.write_text("mission: [")
    aprim_load(p)
'''


def test_plugin_fixtures(pytester, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    # Load the plugin explicitly, whether or not the package is installed with its entry point.
    monkeypatch.setenv("PYTEST_DISABLE_PLUGIN_AUTOLOAD", "1")
    pytester.makepyfile(USER_TESTS)
    result = pytester.runpytest_inprocess("-p", "aprim.testing.pytest_plugin", "--aprim-seed", "5",
                                          "-q")
    result.assert_outcomes(passed=1, failed=2)
    result.stdout.fnmatch_lines(["*campaign refused: not proved: termination*",
                                 "*m.yaml:1:*"])
