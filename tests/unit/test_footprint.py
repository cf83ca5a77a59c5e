"""sim.footprint: the separating-axis overlap of two floor rectangles."""

from __future__ import annotations

import math

import pytest

from sim.footprint import Footprint


@pytest.mark.parametrize(("other", "overlap"), [
    (Footprint(0.45, 0.0, 0.0, 0.2, 0.2), True),    # 5 cm into the base
    (Footprint(0.49, 0.0, 0.0, 0.2, 0.2), True),
    (Footprint(0.5, 0.0, 0.0, 0.2, 0.2), False),    # touching edges are clear
    (Footprint(0.0, 0.46, 0.0, 0.2, 0.2), False),
    (Footprint(0.0, 0.44, 0.0, 0.2, 0.2), True),
    # a box turned 45 degrees: its corner reaches 0.283 m towards the base
    (Footprint(0.57, 0.0, math.pi / 4, 0.2, 0.2), True),
    (Footprint(0.59, 0.0, math.pi / 4, 0.2, 0.2), False),
    # diagonal: clear on the x and y axes' projections only when the box is turned
    (Footprint(0.45, 0.4, math.pi / 4, 0.1, 0.1), False),
])
def test_overlap(other: Footprint, overlap: bool) -> None:
    base = Footprint(0.0, 0.0, 0.0, 0.3, 0.25)
    assert base.overlaps(other) is overlap
    assert other.overlaps(base) is overlap  # symmetric


def test_inflated_keeps_a_margin() -> None:
    base = Footprint(1.0, 2.0, 0.3, 0.3, 0.25)
    ahead = 0.3 + 0.05 + 0.2  # the box's near face 5 cm ahead of the base's front
    box = Footprint(1.0 + ahead * math.cos(0.3), 2.0 + ahead * math.sin(0.3), 0.3, 0.2, 0.2)
    assert not base.overlaps(box)
    assert base.inflated(0.1).overlaps(box)
    assert not base.inflated(0.04).overlaps(box)
