"""Detection acceptance on rendered hand-camera views (issue 6, "Must show"; issue 16: with
the appearance gap — the template a photo of the spine, sensor noise, exposure, motion blur,
calibration error — which ``sim.vision_bench_views`` puts in by default).

Views come from ``sim.vision_bench_views``: real MuJoCo renders of the 640×480 hand camera with
the base off its stop by up to 5 cm / 5°, 0.28–0.45 m from the spines, lighting varied,
look-alikes in view ("Robot Visions", "Robust Vision" and generated ones beside the target),
the target absent in ~40 % of views (other shelves, removed, replaced by a look-alike) and
flat occluders over part of the target. The matcher runs with the configuration SEARCH uses.
The 200-view suite takes 20–45 s (render ~10 ms, match 40–90 ms a frame on a shared core), so
it is ``slow``; the default tier runs the same checks on 40 views of another seed.
"""

from __future__ import annotations

import numpy as np
import pytest

from primitives.vision.benchmark import BenchmarkResult, LabelledView, run_detection_benchmark
from primitives.vision.detection import HAND_CAMERA_CONFIG, Matcher
from primitives.vision.template_match import Image
from sim.vision_bench_views import generate_views

# one worker builds the rendered views once for every test of this file (they share them)
pytestmark = pytest.mark.xdist_group("vision_views")

SUITES = {200: 6, 60: 206, 40: 106}  # views -> seed


def _matcher(template: Image, size: tuple[float, float]) -> Matcher:
    return Matcher(template, size, HAND_CAMERA_CONFIG)


@pytest.fixture(scope="module", params=[pytest.param(40, id="40-views"),
                                        pytest.param(60, id="60-views", marks=pytest.mark.slow),
                                        pytest.param(200, id="200-views", marks=pytest.mark.slow)])
def suite(request: pytest.FixtureRequest) -> tuple[list[LabelledView], BenchmarkResult]:
    n = int(request.param)
    views = list(generate_views(n, SUITES[n]))
    result = run_detection_benchmark(views, _matcher)
    print(f"\nrendered views, seed {SUITES[n]}: {result.summary()}")
    for o in result.failures():
        print("  failure:", o.index, o.outcome, o.tags, o.detection.reason.value,
              round(o.detection.score, 3))
    return views, result


def test_suite_is_what_it_claims(suite: tuple[list[LabelledView], BenchmarkResult]) -> None:
    views, result = suite
    n = len(views)
    assert result.n_views == n
    assert 0.3 * n <= sum(not v.target_present for v in views) <= 0.5 * n
    assert sum(any(t.startswith("lookalike:") for t in v.tags) for v in views) >= 0.45 * n
    assert sum("occluded" in v.tags and v.target_present for v in views) >= n // 50
    distances = [float(t.split(":")[1]) for v in views for t in v.tags
                 if t.startswith("distance:")]
    assert min(distances) >= 0.28 and max(distances) <= 0.45
    assert max(distances) - min(distances) > 0.1


def test_views_carry_the_appearance_gap(suite: tuple[list[LabelledView], BenchmarkResult]
                                        ) -> None:
    """The templates are photos, not the texture; some views were taken while moving."""
    import cv2

    from sim.known_map import target_entry
    from sim.world_loader import DEFAULT_WORLD, load_world

    views, _ = suite
    texture = cv2.cvtColor(target_entry(load_world(DEFAULT_WORLD)).image, cv2.COLOR_RGB2BGR)
    assert not any(np.array_equal(v.template, texture) for v in views)
    assert len({v.template.tobytes() for v in views[:5]}) == 5  # a photo per view
    assert sum("moving" in v.tags for v in views) >= 0.15 * len(views)


def test_precision_at_least_99_percent(suite: tuple[list[LabelledView], BenchmarkResult]
                                       ) -> None:
    _, result = suite
    assert result.precision >= 0.99, result.summary()


def test_recall_at_least_95_percent(suite: tuple[list[LabelledView], BenchmarkResult]) -> None:
    _, result = suite
    assert result.recall >= 0.95, result.summary()


def test_labels_are_whole_spines_of_the_predicted_size(
        suite: tuple[list[LabelledView], BenchmarkResult]) -> None:
    views, _ = suite
    for v in views:
        if v.target_box is not None:
            x, y, w, h = v.target_box
            assert 0 <= x and x + w <= v.camera.width and 0 <= y and y + h <= v.camera.height
            # The measured range is to the shelf front, 1 cm before the spines: boxes come
            # out a few per cent smaller than predicted, never larger.
            assert 0.85 < h / v.camera.size_px(v.spine_size_m[1], v.range_m) < 1.05


def test_views_are_replayable(suite: tuple[list[LabelledView], BenchmarkResult]) -> None:
    views, _ = suite
    again = list(generate_views(3, SUITES[len(views)]))
    for a, b in zip(views[:3], again):
        assert np.array_equal(a.image, b.image) and a.target_box == b.target_box
        assert a.tags == b.tags and a.range_m == b.range_m
    other = next(generate_views(1, SUITES[len(views)] + 1))
    assert not np.array_equal(other.image, views[0].image)
