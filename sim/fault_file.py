"""Simulated fault plans as files (``aprim run --faults PLAN``), and back to JSON for traces.

A :class:`SimFaults` is a :class:`~sim.faults.WorldFaults` (what the robot and world do wrong)
plus the forced primitive failures of :mod:`sim.injection`. The file is YAML::

    kind: sim-faults
    slip: {ratio: 0.05, spread: 0.5, jitter: 0}      # WheelSlip (default: 1 %, the nominal base)
    noise: {encoder: 0.005, range: 0.003, joint: 0.0005, pixel: 0, range_dropout: 0, wrench: 0.15}
    obstacles:                                        # ObstacleAppears: a hidden obstacle comes in
      - {name: cart, at: 5.0, x: 2.4, y: 2.6, yaw: 0}
    target: {kind: moved, at: 0, swap_with: c03}     # TargetFault: absent | moved
    cameras: [{camera: hand, dropout: 0.1}]           # CameraFault (occlusions: [{start, end,
                                                      #   x0, y0, x1, y1}])
    pushes: [{at: 80, duration: 0.3, force: [0, 0, -60]}]          # BookPush
    forced: [{at: 30.0, outcome: fail}]               # the primitive running at 30 s fails there
    appearance:                                       # AppearanceGap (on by default; false: off)
      template: {colour_gain: 0.08, gamma: 0.15, blur_px: 2, scale: 0.02, rotation_deg: 1,
                 jpeg_quality: 75}
      camera: {read: 2, shot: 0.04, exposure: 0.1, shutter_s: 0.01, blur_depth_m: 0.4}
      lighting: {intensity: 0.3, tint: 0.03}
      calibration: {focal: 0.02, principal_px: 3, hand_eye_m: 0.003, hand_eye_deg: 1,
                    base_camera: false}
      map: {position_m: 0.03, yaw_deg: 2}

Every field is optional; unknown fields and bad values are located :class:`SpecError`\\ s
(``plan.yaml:4:7: obstacles[0].at: expected a number``). Hidden obstacle names and book ids
are checked against the world by :func:`check_against_world`.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from sim.appearance import (
    AppearanceGap,
    Calibration,
    CameraNoise,
    Lighting,
    MapError,
    TemplatePhoto,
    appearance_from_json,
)
from sim.faults import (
    BookPush,
    CameraFault,
    ObstacleAppears,
    Occlusion,
    OdometryBias,
    SensorNoise,
    TargetFault,
    WheelSlip,
    WorldFaults,
)
from sim.injection import ForcedFailure
from sim.world import World
from spec.errors import Location, SpecError
from spec.yaml_fields import Fields
from spec.yaml_source import YMap, YNode, YScalar, parse_yaml, read_yaml_file

__all__ = ["SimFaults", "check_against_world", "load_sim_faults", "parse_sim_faults",
           "read_appearance", "sim_faults_from_json", "sim_faults_to_json"]

KIND = "sim-faults"


@dataclass(frozen=True, slots=True)
class SimFaults:
    """What goes wrong in one simulated run."""

    plan: WorldFaults = field(default_factory=WorldFaults)
    forced: tuple[ForcedFailure, ...] = ()
    source: str = ""
    # where the names checked against the world were written (field path -> location)
    where: tuple[tuple[str, Location], ...] = ()

    def loc(self, path: str) -> Location:
        return dict(self.where).get(path, Location(self.source or "<faults>"))


def sim_faults_to_json(f: SimFaults) -> dict[str, Any]:
    """The plan as JSON (the trace header's ``fault_plan``)."""
    out: dict[str, Any] = {"kind": KIND, **asdict(f.plan),
                           "forced": [asdict(x) for x in f.forced]}
    if f.source:
        out["source"] = f.source
    return out


def _opt_num(f: Fields, key: str) -> float | None:
    return f.num(key) if f.has(key) else None


def _items(f: Fields, key: str) -> list[tuple[YNode, str]]:
    seq = f.opt_seq(key)
    return [] if seq is None else [(x, f"{key}[{i}]") for i, x in enumerate(seq.items)]


def _section(f: Fields, key: str) -> Fields | None:
    """The sub-mapping ``key`` (None when written ``false``: that part of the gap is off)."""
    node = f.raw(key)
    if node is None:
        return Fields(YMap((), f.node.loc), f.sub(key))
    if isinstance(node, YScalar) and node.value is False:
        return None
    return Fields(node, f.sub(key))


def read_appearance(top: Fields) -> AppearanceGap:
    """The ``appearance`` block of ``top`` (a sim fault plan's or a campaign ranges file's):
    omitted fields keep their defaults, ``false`` turns the whole gap (or one part of it) off;
    every value is capped (docs/simulation.md)."""
    node = top.raw("appearance")
    if node is None:
        return AppearanceGap()
    if isinstance(node, YScalar) and isinstance(node.value, bool):
        return AppearanceGap() if node.value else AppearanceGap.none()
    a = Fields(node, "appearance")
    off = AppearanceGap.none()
    d = AppearanceGap()
    t = _section(a, "template")
    template = off.template if t is None else TemplatePhoto(
        t.num("colour_gain", d.template.colour_gain, 0.0, 0.5),
        t.num("gamma", d.template.gamma, 0.0, 0.5), t.num("blur_px", d.template.blur_px, 0.0, 10.0),
        t.num("scale", d.template.scale, 0.0, 0.2),
        t.num("rotation_deg", d.template.rotation_deg, 0.0, 10.0),
        t.integer("jpeg_quality", d.template.jpeg_quality, 0, 100))
    c = _section(a, "camera")
    camera = off.camera if c is None else CameraNoise(
        c.num("read", d.camera.read, 0.0, 50.0), c.num("shot", d.camera.shot, 0.0, 5.0),
        c.num("exposure", d.camera.exposure, 0.0, 0.5),
        c.num("shutter_s", d.camera.shutter_s, 0.0, 0.1),
        c.num("blur_depth_m", d.camera.blur_depth_m, 0.05, 10.0))
    li = _section(a, "lighting")
    lighting = off.lighting if li is None else Lighting(
        li.num("intensity", d.lighting.intensity, 0.0, 0.9), li.num("tint", d.lighting.tint, 0.0, 0.3))
    ca = _section(a, "calibration")
    calibration = off.calibration if ca is None else Calibration(
        ca.num("focal", d.calibration.focal, 0.0, 0.2),
        ca.num("principal_px", d.calibration.principal_px, 0.0, 50.0),
        ca.num("hand_eye_m", d.calibration.hand_eye_m, 0.0, 0.05),
        ca.num("hand_eye_deg", d.calibration.hand_eye_deg, 0.0, 10.0),
        ca.flag("base_camera", d.calibration.base_camera))
    mp = _section(a, "map")
    map_error = off.map if mp is None else MapError(
        mp.num("position_m", d.map.position_m, 0.0, 0.5), mp.num("yaw_deg", d.map.yaw_deg, 0.0, 20.0))
    for part in (t, c, li, ca, mp):
        if part is not None:
            part.finish()
    a.finish()
    return AppearanceGap(template, camera, lighting, calibration, map_error)


def _build(node: YNode, source: str) -> SimFaults:
    top = Fields(node, "")
    kind = top.text("kind", KIND, (KIND,))
    assert kind == KIND
    plan = WorldFaults()
    slip, noise = plan.slip, plan.noise
    if top.has("slip"):
        s = Fields(top.need("slip"), "slip")
        slip = WheelSlip(s.num("ratio", 0.0, 0.0, 0.9), s.num("spread", 0.5, 0.0, 1.0),
                         s.num("jitter", 0.0, 0.0, 0.5))
        s.finish()
    if top.has("noise"):
        n = Fields(top.need("noise"), "noise")
        # caps: noise far past any sensor's range only overflows the simulation
        noise = SensorNoise(n.num("encoder", 0.0, 0.0, 1.0), n.num("range", 0.0, 0.0, 10.0),
                            n.num("range_dropout", 0.0, 0.0, 1.0), n.num("joint", 0.0, 0.0, 1.0),
                            n.num("pixel", 0.0, 0.0, 255.0), n.num("wrench", 0.0, 0.0, 100.0))
        n.finish()
    where: list[tuple[str, Location]] = []
    obstacles = []
    for item, path in _items(top, "obstacles"):
        o = Fields(item, path)
        where.append((f"{path}.name", o.loc_of("name").loc))
        obstacles.append(ObstacleAppears(o.text("name"), o.num("at", lo=0.0), _opt_num(o, "x"),
                                         _opt_num(o, "y"), _opt_num(o, "yaw")))
        o.finish()
    target = None
    if top.has("target"):
        t = Fields(top.need("target"), "target")
        which = t.text("kind", choices=("absent", "moved"))
        swap = t.text("swap_with") if t.has("swap_with") else None
        where.append(("target.swap_with", t.loc_of("swap_with").loc))
        target = TargetFault("absent" if which == "absent" else "moved", t.num("at", 0.0, 0.0),
                             swap)
        t.finish()
    cameras = []
    for item, path in _items(top, "cameras"):
        c = Fields(item, path)
        cam = c.text("camera", choices=("hand", "base"))
        occ = []
        for oi, opath in _items(c, "occlusions"):
            o = Fields(oi, f"{path}.{opath}")
            oc = Occlusion(o.num("start", lo=0.0), o.num("end", lo=0.0),
                           o.num("x0", 0.25, 0.0, 1.0), o.num("y0", 0.25, 0.0, 1.0),
                           o.num("x1", 0.75, 0.0, 1.0), o.num("y1", 0.75, 0.0, 1.0))
            for lo_key, hi_key, lo, hi in (("start", "end", oc.start, oc.end),
                                           ("x0", "x1", oc.x0, oc.x1), ("y0", "y1", oc.y0, oc.y1)):
                if hi < lo:
                    raise SpecError(o.loc_of(hi_key).loc, o.sub(hi_key),
                                    f"{hi_key} {hi:g} is before {lo_key} {lo:g}")
            occ.append(oc)
            o.finish()
        cameras.append(CameraFault("hand" if cam == "hand" else "base",
                                   c.num("dropout", 0.0, 0.0, 1.0), tuple(occ)))
        c.finish()
    pushes = []
    for item, path in _items(top, "pushes"):
        p = Fields(item, path)
        fx, fy, fz = p.floats("force", 3)
        where.append((f"{path}.book", p.loc_of("book").loc))
        pushes.append(BookPush(p.num("at", lo=0.0), p.num("duration", positive=True),
                               (fx, fy, fz), p.text("book") if p.has("book") else None))
        p.finish()
    forced = []
    for item, path in _items(top, "forced"):
        fo = Fields(item, path)
        outcome = fo.text("outcome", "fail", ("fail", "giveup"))
        forced.append(ForcedFailure(fo.num("at", lo=0.0), "fail" if outcome == "fail"
                                    else "giveup"))
        fo.finish()
    appearance = read_appearance(top)
    top.finish()
    full = WorldFaults(slip, plan.bias, noise, tuple(cameras), tuple(obstacles), target,
                     tuple(pushes), appearance)
    return SimFaults(full, tuple(sorted(forced, key=lambda x: x.at)), source, tuple(where))


def parse_sim_faults(text: str, file: str = "<faults>") -> SimFaults:
    return _build(parse_yaml(text, file), file)


def load_sim_faults(path: str | Path) -> SimFaults:
    """Read a sim fault-plan file; every problem is a located :class:`SpecError`."""
    return _build(read_yaml_file(path), str(path))


def check_against_world(f: SimFaults, world: World) -> None:
    """Refuse names the world does not have (hidden obstacles, books)."""
    hidden = {o.name for o in world.obstacles if o.hidden}
    for i, o in enumerate(f.plan.obstacles):
        if o.name not in hidden:
            raise SpecError(f.loc(f"obstacles[{i}].name"), f"obstacles[{i}].name",
                            f"world {world.name!r} has no hidden obstacle {o.name!r} "
                            f"(it has: {', '.join(sorted(hidden)) or 'none'})")
    r = world.room
    for i, o in enumerate(f.plan.obstacles):
        x = o.x if o.x is not None else r.xmin
        y = o.y if o.y is not None else r.ymin
        if not (r.xmin <= x <= r.xmax and r.ymin <= y <= r.ymax):
            raise SpecError(f.loc(f"obstacles[{i}].name"), f"obstacles[{i}]",
                            f"({x:g}, {y:g}) is outside the room ({r.xmin:g}..{r.xmax:g} x "
                            f"{r.ymin:g}..{r.ymax:g})")
    books = {b.id for b in world.catalogue}
    t = f.plan.target
    if t is not None and t.swap_with is not None and t.swap_with not in books:
        raise SpecError(f.loc("target.swap_with"), "target.swap_with", f"no book {t.swap_with!r} in the world")
    for i, p in enumerate(f.plan.pushes):
        if p.book is not None and p.book not in books:
            raise SpecError(f.loc(f"pushes[{i}].book"), f"pushes[{i}].book", f"no book {p.book!r} in the world")


def sim_faults_from_json(data: dict[str, Any], where: Location,
                         field_name: str = "header.fault_plan") -> SimFaults:
    """Rebuild the plan :func:`sim_faults_to_json` wrote (a trace header's ``fault_plan``);
    anything else is a SpecError at ``where``."""
    try:
        cams = tuple(CameraFault(c["camera"], float(c["dropout"]),
                                 tuple(Occlusion(**o) for o in c["occlusions"]))
                     for c in data["cameras"])
        t = data["target"]
        plan = WorldFaults(WheelSlip(**data["slip"]), OdometryBias(**data["bias"]),
                         SensorNoise(**data["noise"]), cams,
                         tuple(ObstacleAppears(**o) for o in data["obstacles"]),
                         None if t is None else TargetFault(**t),
                         tuple(BookPush(p["at"], p["duration"], tuple(p["force"]), p["book"])
                               for p in data["pushes"]),
                         appearance_from_json(data.get("appearance")))
        forced = tuple(ForcedFailure(float(x["at"]), x["outcome"]) for x in data["forced"])
    except (KeyError, TypeError, ValueError) as exc:
        raise SpecError(where, field_name, f"not a simulated fault plan ({exc})") from None
    return SimFaults(plan, forced, str(data.get("source", "")))
