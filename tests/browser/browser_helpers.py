"""Small helpers for the browser tests."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import Any

__all__ = ["PageLog", "page_data", "wait_for_video"]


@dataclass
class PageLog:
    """What went wrong while a page loaded and ran."""

    problems: list[str] = field(default_factory=list)


def wait_for_video(page: Any, timeout_ms: int = 15_000) -> None:
    """Until the report's video (if any) has finished seeking and has a frame to show."""
    page.wait_for_function("() => { const v = document.getElementById('run-video'); "
                           "return !v || (!v.seeking && v.readyState >= 2); }",
                           timeout=timeout_ms)


def page_data(page: Any) -> dict[str, Any]:
    """The run data the report embeds."""
    return dict(json.loads(page.evaluate(
        "() => document.getElementById('run-data').textContent")))
