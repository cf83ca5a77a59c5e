"""Snapshots of the default world and recorded runs come out as real, non-blank images."""

from __future__ import annotations

from pathlib import Path

import cv2
import mujoco
import numpy as np

from sim.faults import WorldFaults
from sim.mujoco_robot import MujocoRobot
from sim.recording import FrameRecorder, write_frames
from sim.rendering import CameraRenderer
from sim.view import write_snapshots
from sim.world import World
from sim.world_loader import DEFAULT_WORLD


def test_write_snapshots(tmp_path: Path) -> None:
    paths = write_snapshots(DEFAULT_WORLD, tmp_path / "snaps")
    assert [p.name for p in paths] == ["overview.png", "topdown.png", "hand_camera.png",
                                       "base_camera.png"]
    for p in paths:
        img = cv2.imread(str(p))
        assert img is not None and img.shape[0] >= 240
        assert img.std() > 20, p.name  # not blank
    top = cv2.imread(str(paths[1]))
    assert top is not None and top.shape[:2] == (960, 1280)


def test_sensor_frames_render_without_shadows_and_repeat_exactly(office: World) -> None:
    """Sensor cameras draw no shadows or reflections (what makes them cheap; bench/sim_speed.py
    measures the speed) while snapshots for people keep both; the same state gives the same frame."""
    robot = MujocoRobot(office, seed=0, faults=WorldFaults.ideal())
    sensor = CameraRenderer(robot.model, 320, 240)
    snapshot = CameraRenderer(robot.model, 320, 240, quality=True)
    try:
        for renderer, on in ((sensor, 0), (snapshot, 1)):
            flags = renderer._renderer.scene.flags
            assert flags[mujoco.mjtRndFlag.mjRND_SHADOW] == on
            assert flags[mujoco.mjtRndFlag.mjRND_REFLECTION] == on
        first = sensor.render(robot.data, "hand_cam")
        assert first.shape == (240, 320, 3) and first.std() > 5
        assert np.array_equal(first, sensor.render(robot.data, "hand_cam"))
        assert not np.array_equal(first, snapshot.render(robot.data, "hand_cam"))
    finally:
        sensor.close()
        snapshot.close()


def test_culled_geoms_leave_the_frame_unchanged(office: World) -> None:
    """Sensor renderers leave out the geoms wholly outside the view frustum: the same frame,
    pixel for pixel, for the base and hand cameras, a fixed and a free camera, from poses all
    over the room. Controls: geoms are culled at all, and hiding one geom that is in view is
    seen by the comparison."""
    robot = MujocoRobot(office, seed=0, faults=WorldFaults.ideal())
    m, d = robot.model, robot.data
    rng = np.random.default_rng(5)
    free = mujoco.MjvCamera()
    free.type = mujoco.mjtCamera.mjCAMERA_FREE
    free.distance, free.elevation = 2.5, -35.0
    culling, plain = CameraRenderer(m, 320, 240), CameraRenderer(m, 320, 240, cull=False)
    room = office.room
    culled = 0
    try:
        for _ in range(6):
            x, y = rng.uniform(room.xmin + 0.5, room.xmax - 0.5, 2)
            d.qpos[robot._base_q:robot._base_q + 3] = (x, y, rng.uniform(-np.pi, np.pi))
            mujoco.mj_forward(m, d)
            free.lookat[:] = (x, y, 0.6)
            free.azimuth = float(rng.uniform(0.0, 360.0))
            for cam in ("base_cam", "hand_cam", "overview", free):
                frame = culling.render(d, cam)
                culled += int(culling._outside_view(d).sum())
                assert np.array_equal(frame, plain.render(d, cam)), cam
        assert culled > 100  # the frustum test does leave geoms out
        # Control: a geom in view, hidden, changes the frame the comparison sees.
        d.qpos[robot._base_q:robot._base_q + 3] = (office.start.x, office.start.y,
                                                   office.start.yaw)
        mujoco.mj_forward(m, d)
        frame = plain.render(d, "overview")
        inside = np.flatnonzero(~plain._outside_view(d) & (m.geom_type == 6))
        seen = next(i for i in inside if m.geom_rbound[i] > 0.3)
        group = int(m.geom_group[seen])
        m.geom_group[seen] = 5
        try:
            assert not np.array_equal(frame, plain.render(d, "overview"))
        finally:
            m.geom_group[seen] = group
    finally:
        culling.close()
        plain.close()


def test_record_gif_and_mp4(office: World, tmp_path: Path) -> None:
    robot = MujocoRobot(office, seed=0, faults=WorldFaults.ideal())
    rec = FrameRecorder(robot.model, "overview", 160, 120)
    robot.set_base_twist(0.5, 0.0, 0.0)
    for _ in range(6):  # 1.5 m: from below the overview camera (at the start the robot is out
        robot.step(0.5)  # of its view since the mast moved to the base's back) into the picture
        rec.capture(robot.data)
    assert not np.array_equal(rec.frames[0], rec.frames[-1])  # the robot moved in the picture
    gif = rec.save(tmp_path / "run.gif", fps=5)
    mp4 = write_frames(rec.frames, tmp_path / "run.mp4", fps=5)
    assert gif.stat().st_size > 1000 and mp4.stat().st_size > 1000
    cap = cv2.VideoCapture(str(mp4))
    n = 0
    while cap.read()[0]:
        n += 1
    cap.release()
    assert n == 6
