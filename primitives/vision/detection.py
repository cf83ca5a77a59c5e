"""Detection of one target spine in one hand-camera frame.

A :class:`Matcher` is configured once with the target's catalogue template and physical
spine size; :meth:`Matcher.match` then answers every frame with a :class:`Detection` whose
``status`` is FOUND or ABSENT (never an exception for an unlucky frame). Misuse — a flat
template, a wrong image type, a non-positive range — raises ``ValueError``.

Decision rule, in order (thresholds in :class:`MatcherConfig`, reasons in :class:`Reason`):

1. the predicted size must be matchable (``TOO_SMALL``) and fit in the frame (``OUT_OF_VIEW``);
2. correlation peaks over the scale band, suppressed across scales (NMS);
3. peaks whose colour differs from the template are discarded (``COLOUR_MISMATCH`` if that
   leaves nothing although a peak correlated well);
4. the best remaining peak must score at least ``min_score`` (``LOW_SCORE``);
5. it must beat the next remaining peak by ``min_margin`` (``AMBIGUOUS``): two spines that
   both look like the target is a frame SEARCH must not decide on.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum

import numpy as np

from primitives.vision.camera import CameraIntrinsics
from primitives.vision.template_match import (
    Box,
    Candidate,
    Image,
    band_scores,
    box_iou,
    check_template_texture,
    colour_distance,
    find_candidates,
    non_max_suppression,
    occluded_rows,
    predicted_size_px,
    refine_candidate,
    to_gray,
)

__all__ = ["HAND_CAMERA_CONFIG", "Detection", "DetectionStatus", "Matcher", "MatcherConfig",
           "Reason"]


class DetectionStatus(Enum):
    FOUND = "found"
    ABSENT = "absent"


class Reason(Enum):
    """Why a frame was decided the way it was."""

    MATCHED = "matched"
    LOW_SCORE = "low_score"
    AMBIGUOUS = "ambiguous"
    COLOUR_MISMATCH = "colour_mismatch"
    TOO_SMALL = "too_small"
    OUT_OF_VIEW = "out_of_view"


@dataclass(frozen=True, slots=True)
class Detection:
    """The answer for one frame.

    ``box`` is the best peak's box (also reported when ABSENT, for diagnosis; ``None`` if no
    peak was measured). ``score`` and ``second_score`` are NCC values in [-1, 1] of the best
    and the runner-up colour-consistent peak; ``margin`` is their difference. ``colour_distance``
    is the best peak's Lab (a*, b*) distance to the template; ``scale`` its scale relative to
    the size predicted from the range. ``score`` is the *verified* score: the weakest of the
    per-band correlations (:func:`~primitives.vision.template_match.band_scores`);
    ``coarse_score`` is the whole-spine correlation that proposed the box; ``occluded_bands``
    how many bands were featureless (treated as occluded, ignored by the score).
    """

    status: DetectionStatus
    reason: Reason
    box: Box | None
    score: float
    second_score: float
    margin: float
    colour_distance: float
    scale: float
    coarse_score: float = -1.0
    occluded_bands: int = 0

    @property
    def found(self) -> bool:
        return self.status is DetectionStatus.FOUND

    @property
    def centre(self) -> tuple[float, float] | None:
        """Box centre in continuous pixel coordinates, or ``None`` without a box."""
        if self.box is None:
            return None
        x, y, w, h = self.box
        return (x + w / 2.0, y + h / 2.0)


@dataclass(frozen=True, slots=True)
class MatcherConfig:
    """Thresholds of the matcher; see ``docs/vision.md`` for why each has its value."""

    scale_band: tuple[float, ...] = (0.9, 0.95, 1.0, 1.05, 1.1)
    min_score: float = 0.8
    min_margin: float = 0.03
    min_coarse_score: float = 0.2
    verify_bands: int = 6
    slack_x_frac: float = 0.2
    slack_y_px: int = 2
    slack_y_frac: float = 0.0125
    max_occluded_bands: int = 2
    occlusion_penalty: float = 0.0  # subtracted from the score per occluded band
    refine_factors: tuple[float, ...] = (0.97, 0.98, 0.99, 1.01, 1.02, 1.03)
    refine_window_px: int = 2
    max_colour_distance: float = 18.0
    colour_bands: int = 3
    peaks_per_scale: int = 4
    nms_iou: float = 0.3
    max_candidates: int = 10
    min_template_std: float = 6.0
    min_template_gradient: float = 1.5
    min_size_px: int = 6

    def __post_init__(self) -> None:
        if not self.scale_band or any(not (0.1 <= s <= 10.0) for s in self.scale_band):
            raise ValueError(f"MatcherConfig.scale_band must be non-empty, in [0.1, 10]: "
                             f"{self.scale_band}")
        if not -1.0 <= self.min_score <= 1.0:
            raise ValueError(f"MatcherConfig.min_score must be in [-1, 1]: {self.min_score}")
        if self.min_margin < 0.0 or self.max_colour_distance <= 0.0:
            raise ValueError("MatcherConfig: min_margin must be >= 0, max_colour_distance > 0")
        if self.colour_bands < 1 or self.peaks_per_scale < 1 or self.max_candidates < 1:
            raise ValueError("MatcherConfig: colour_bands, peaks_per_scale, max_candidates >= 1")
        if self.min_size_px < 4:
            raise ValueError(f"MatcherConfig.min_size_px must be >= 4: {self.min_size_px}")


#: Thresholds for the robot's 640×480 hand camera, set on rendered views (``sim.vision_bench_views``,
#: 500 views, seeds 4 and 5): true targets verified at 0.89 and above (occluded ones too),
#: look-alikes at 0.84 at most (a05 "Robot Visions" with its last letter occluded); lighting
#: tints move a true target's colour up to 19 Lab units. The defaults (0.80, 18) were set on
#: the 320×240 synthetic fixtures, where scores are lower all round. With the appearance gap
#: (issue 16: the template a photo, sensor noise, calibration error) a look-alike whose one
#: differing word was under an occluder reached 0.88 on its remaining bands: a band left out
#: is evidence missing, so each costs ``occlusion_penalty`` (true targets with one band
#: occluded verified at 0.94 and above).
HAND_CAMERA_CONFIG = MatcherConfig(min_score=0.86, max_colour_distance=24.0,
                                   occlusion_penalty=0.02)


@dataclass(frozen=True, slots=True)
class _Verified:
    cand: Candidate
    score: float  # weakest band
    colour: float
    occluded: int


def _suppress(checked: list[_Verified], iou: float) -> list[_Verified]:
    """NMS over verified candidates, best verified score first (see ``non_max_suppression``)."""
    order = sorted(checked, key=lambda v: v.score, reverse=True)
    kept = non_max_suppression([Candidate(v.score, v.cand.box, v.cand.scale) for v in order], iou)
    keep = {(k.box, k.scale) for k in kept}
    out: list[_Verified] = []
    for v in order:
        key = (v.cand.box, v.cand.scale)
        if key in keep:
            out.append(v)
            keep.discard(key)
    return out


def _absent(reason: Reason, best: _Verified | None = None, second: float = -1.0) -> Detection:
    if best is None:
        return Detection(DetectionStatus.ABSENT, reason, None, -1.0, -1.0, 0.0, math.inf, 0.0)
    return Detection(DetectionStatus.ABSENT, reason, best.cand.box, best.score, second,
                     best.score - second, best.colour, best.cand.scale, best.cand.score,
                     best.occluded)


class Matcher:
    """Finds one book spine, given its catalogue template and physical size.

    ``template`` is a BGR ``uint8`` image of the spine (any resolution; only its content and
    aspect matter), ``spine_size_m`` the spine's ``(width, height)`` in metres. The instance
    holds no state that changes between frames.

    Raises:
        ValueError: the template is not a BGR uint8 image, is too small, or is flat
            (grey std-dev or gradient energy under the configured minimum); the spine size
            is not positive.
    """

    __slots__ = ("_config", "_spine_size_m", "_template", "_template_gray")

    def __init__(self, template: Image, spine_size_m: tuple[float, float],
                 config: MatcherConfig | None = None) -> None:
        cfg = config if config is not None else MatcherConfig()
        if not isinstance(template, np.ndarray) or template.dtype != np.uint8 \
                or template.ndim != 3 or template.shape[2] != 3:
            raise ValueError("Matcher: template must be an HxWx3 BGR uint8 image, got "
                             f"{getattr(template, 'dtype', type(template))} "
                             f"{getattr(template, 'shape', '')}")
        w_m, h_m = (float(v) for v in spine_size_m)
        if not (w_m > 0.0 and h_m > 0.0 and math.isfinite(w_m) and math.isfinite(h_m)):
            raise ValueError(f"Matcher: spine_size_m must be positive (w, h) metres: {spine_size_m}")
        check_template_texture(template, cfg.min_template_std, cfg.min_template_gradient)
        self._config = cfg
        self._spine_size_m = (w_m, h_m)
        self._template = np.ascontiguousarray(template)
        self._template_gray = to_gray(self._template)

    @property
    def config(self) -> MatcherConfig:
        return self._config

    @property
    def spine_size_m(self) -> tuple[float, float]:
        return self._spine_size_m

    def predicted_size(self, range_m: float, cam: CameraIntrinsics) -> tuple[float, float]:
        """``(width, height)`` in pixels the spine should have at ``range_m``."""
        return predicted_size_px(self._spine_size_m, range_m, cam)

    def match(self, image: Image, range_m: float, cam: CameraIntrinsics,
              scales: tuple[float, ...] | None = None) -> Detection:
        """Decide whether the target is in ``image`` (BGR uint8, ``cam``-sized).

        ``range_m`` is the depth of the shelf face along the optical axis. ``scales``
        overrides the configured band (the benchmark baseline uses a wide pyramid).
        """
        cfg = self._config
        if not isinstance(image, np.ndarray) or image.dtype != np.uint8 or image.ndim != 3 \
                or image.shape[2] != 3:
            raise ValueError("Matcher.match: image must be an HxWx3 BGR uint8 frame (the colour "
                             f"check needs colour), got {getattr(image, 'shape', type(image))}")
        gray = to_gray(image)
        if gray.shape[:2] != (cam.height, cam.width):
            raise ValueError(f"Matcher.match: image is {gray.shape[1]}x{gray.shape[0]} but the "
                             f"camera is {cam.width}x{cam.height}")
        w_px, h_px = self.predicted_size(range_m, cam)
        band = cfg.scale_band if scales is None else scales
        if min(w_px, h_px) * max(band) < cfg.min_size_px:
            return _absent(Reason.TOO_SMALL)
        if w_px * min(band) > cam.width or h_px * min(band) > cam.height:
            return _absent(Reason.OUT_OF_VIEW)
        # Proposals: merge only near-duplicates (same spot, neighbouring scale) before
        # verification; a misaligned coarse peak must not suppress the true, weaker one.
        proposals = sorted(
            find_candidates(gray, self._template_gray, (w_px, h_px), band,
                            cfg.peaks_per_scale, cfg.min_coarse_score),
            key=lambda c: c.score, reverse=True)
        cands: list[Candidate] = []
        for c in proposals:
            if all(box_iou(c.box, k.box) < 0.6 for k in cands):
                cands.append(c)
            if len(cands) == cfg.max_candidates:
                break
        if not cands:
            return _absent(Reason.LOW_SCORE)
        cands = [refine_candidate(gray, self._template_gray, c, cfg.refine_factors,
                                  cfg.refine_window_px) for c in cands]
        checked = [self._verify(gray, image, c) for c in cands]
        checked = [v for v in checked if v.occluded <= cfg.max_occluded_bands]
        # Full suppression on the verified score: one answer per spine.
        checked = _suppress(checked, cfg.nms_iou)
        verified = [v for v in checked if v.colour <= cfg.max_colour_distance]
        colour_rejects = [v for v in checked if v.colour > cfg.max_colour_distance]  # sorted
        if not verified:
            if colour_rejects and colour_rejects[0].score >= cfg.min_score:
                return _absent(Reason.COLOUR_MISMATCH, colour_rejects[0])
            return _absent(Reason.LOW_SCORE, colour_rejects[0] if colour_rejects else None)
        best = verified[0]
        second = verified[1].score if len(verified) > 1 else -1.0
        if best.score < cfg.min_score:
            if colour_rejects and colour_rejects[0].score >= cfg.min_score:
                return _absent(Reason.COLOUR_MISMATCH, colour_rejects[0])  # the strong peak
            return _absent(Reason.LOW_SCORE, best, second)
        if best.score - second < cfg.min_margin:
            return _absent(Reason.AMBIGUOUS, best, second)
        return Detection(DetectionStatus.FOUND, Reason.MATCHED, best.cand.box, best.score, second,
                         best.score - second, best.colour, best.cand.scale, best.cand.score,
                         best.occluded)

    def _verify(self, gray: Image, image: Image, c: Candidate) -> _Verified:
        cfg = self._config
        hidden = occluded_rows(gray, c.box, self._template_gray)
        bands = band_scores(gray, c.box, self._template_gray, cfg.verify_bands,
                            max(2, round(cfg.slack_x_frac * c.box[2])),
                            max(cfg.slack_y_px, round(cfg.slack_y_frac * c.box[3])), hidden)
        dist = colour_distance(image, c.box, self._template, cfg.colour_bands, hidden)
        score = bands.weakest() - cfg.occlusion_penalty * bands.n_occluded
        return _Verified(c, score, dist, bands.n_occluded)
