"""A headless Chromium for the report tests (Debian's ``chromium`` driven by Playwright).

The browser is Debian's, not one Playwright downloads: ``.ci/run`` installs ``chromium`` and the
``browser`` extra installs Playwright for Python. Where either is missing the tests skip with a
reason. ``browser_page`` records every console error, uncaught exception, failed request and
HTTP error status, so a test can require that a page loaded cleanly.
"""

from __future__ import annotations

import os
import shutil
from collections.abc import Iterator
from typing import Any

os.environ.setdefault("MUJOCO_GL", "egl")

import pytest
from browser_helpers import PageLog

CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu",
                 "--disable-background-networking", "--disable-component-update",
                 "--disable-sync", "--no-first-run"]


def chromium_path() -> str | None:
    for name in ("chromium", "chromium-browser"):
        found = shutil.which(name) or (f"/usr/bin/{name}" if os.path.exists(f"/usr/bin/{name}")
                                       else None)
        if found:
            return found
    return None


@pytest.fixture(scope="session")
def browser() -> Iterator[Any]:
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        pytest.skip("Playwright for Python is not installed (pip install -e '.[browser]')")
    exe = chromium_path()
    if exe is None:
        pytest.skip("no Chromium installed (Debian: apt-get install chromium)")
    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=exe, args=CHROMIUM_ARGS)
        yield b
        b.close()


@pytest.fixture
def browser_page(browser: Any) -> Iterator[tuple[Any, PageLog]]:
    page = browser.new_page(viewport={"width": 1500, "height": 1300})
    log = PageLog()
    page.on("console", lambda m: log.problems.append(f"console {m.type}: {m.text}")
            if m.type in ("error", "warning") else None)
    page.on("pageerror", lambda e: log.problems.append(f"uncaught: {e}"))
    page.on("requestfailed", lambda r: log.problems.append(f"request failed: {r.url}"))
    page.on("response", lambda r: log.problems.append(f"HTTP {r.status}: {r.url}")
            if r.status >= 400 else None)
    yield page, log
    page.close()
