"""The run recording keeps the robot in view (issue 17): in every frame of the follow camera
the robot's own geoms cover a real share of the picture, measured by MuJoCo's segmentation
rendering, while the fixed overview camera alone loses it (the control: the start area)."""

from __future__ import annotations

import mujoco
import numpy as np

from sim.faults import WorldFaults
from sim.mujoco_robot import MujocoRobot
from sim.run_recording import RecordingRobot
from sim.world import World


def _robot_share(r: mujoco.Renderer, model: mujoco.MjModel, data: mujoco.MjData,
                 camera: object) -> float:
    """Fraction of the pixels that show a geom of the robot (a body under ``base``)."""
    base = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "base")
    robot_geoms = {g for g in range(model.ngeom) if model.body_rootid[model.geom_bodyid[g]]
                   == model.body_rootid[base]}
    r.update_scene(data, camera)
    seg = r.render()
    ids, types = seg[..., 0], seg[..., 1]
    mask = np.isin(ids, list(robot_geoms)) & (types == int(mujoco.mjtObj.mjOBJ_GEOM))
    return float(mask.mean())


def test_follow_camera_keeps_the_robot_in_view_where_the_overview_does_not(
        office: World) -> None:
    robot = MujocoRobot(office, seed=0, faults=WorldFaults.ideal())
    rec = RecordingRobot(robot, every=0.5, size=(160, 120))
    seg = mujoco.Renderer(robot.model, 120, 160)
    seg.enable_segmentation_rendering()
    try:
        # at the start, and driving: forward, then turning and driving on
        follow, overview = [], []
        for twist in ((0.0, 0.0, 0.0), (0.4, 0.0, 0.0), (0.3, 0.0, 0.6), (0.4, 0.2, 0.0)):
            robot.set_base_twist(*twist)
            for _ in range(3):
                rec.step(0.5)
                follow.append(_robot_share(seg, robot.model, robot.data, rec._cam))
                overview.append(_robot_share(seg, robot.model, robot.data, "overview"))
        assert len(rec.frames) >= 12
        assert min(follow) > 0.02, follow  # the robot is always a visible part of the picture
        assert min(overview) < 0.002, overview  # control: the overview misses the start area
    finally:
        seg.close()
        rec.close()
        robot.close()


def test_every_frame_names_its_step_row_and_time() -> None:
    """The banner of a frame names the step running at its time (a zero-length decision step
    hands over to the next one at once), and frames stay an even size for H.264."""
    from sim.run_media import StepMark, _banner, compose_frame
    from sim.run_recording import RecordedFrame

    marks = [StepMark(0, 0, "START", 0.0, 0.0), StepMark(1, 1, "MOVE_TO(TARGET_POS)", 0.0, 13.5),
             StepMark(2, 2, "SEARCH(TARGET)", 13.5, 26.2), StepMark(3, 10, "CHANGE(TARGET)",
                                                                    26.2, 26.2),
             StepMark(4, 1, "MOVE_TO(TARGET_POS)", 26.2, 41.4)]
    assert _banner(marks, 0.0).startswith("step 1   row 1 MOVE_TO(TARGET_POS)")
    assert _banner(marks, 20.0).startswith("step 2   row 2 SEARCH(TARGET)")
    assert _banner(marks, 30.0).startswith("step 4   row 1 MOVE_TO(TARGET_POS)")
    assert _banner(marks, 30.0).endswith("t =  30.0 s")
    img = np.zeros((301, 401, 3), np.uint8)
    out = compose_frame(RecordedFrame(1.0, img, img), "step 1")
    assert out.shape[0] % 2 == 0 and out.shape[1] % 2 == 0
