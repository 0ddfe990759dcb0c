"""Looking at a run from outside the robot: a chase camera recorded to MP4, and the passive viewer paced to
wall-clock time. Both are frame hooks (`hook(twin)` once per gait tick) with a `close()`.
"""

import time

import mujoco

CHASE = {"distance": 0.9, "azimuth": 120.0, "elevation": -20.0}  # the third-person view, m and deg


def chase_camera(twin):
    """A free camera behind and above segment a (mujoco.MjvCamera), following it."""
    cam = mujoco.MjvCamera()
    cam.distance, cam.azimuth, cam.elevation = CHASE["distance"], CHASE["azimuth"], CHASE["elevation"]
    cam.lookat[:] = twin.data.xpos[twin.model.body("a").id]
    return cam


class ChaseVideo:
    """Records the chase camera at `fps` into an MP4 at `path` (opened at the first frame)."""

    def __init__(self, path, fps=30, size=(640, 480)):
        self.path, self.fps, self.size = str(path), fps, size
        self._writer = self._renderer = self._cam = None
        self._next = 0.0

    def __call__(self, twin):
        if twin.now() < self._next:
            return
        self._next = twin.now() + 1.0 / self.fps
        if self._writer is None:
            import imageio.v2 as imageio

            self._writer = imageio.get_writer(self.path, fps=self.fps, macro_block_size=8)
            self._renderer = mujoco.Renderer(twin.model, self.size[1], self.size[0])
            self._cam = chase_camera(twin)
        self._cam.lookat[:] = twin.data.xpos[twin.model.body("a").id]
        self._renderer.update_scene(twin.data, camera=self._cam)
        self._writer.append_data(self._renderer.render())

    def close(self):
        if self._writer is not None:
            self._writer.close()
            self._renderer.close()
            self._writer = self._renderer = None


class PacedViewer:
    """The passive MuJoCo viewer, kept in step with the run and no faster than wall-clock time."""

    def __init__(self):
        self._viewer = None
        self._start = None  # (wall s, simulated s) at the first frame

    def __call__(self, twin):
        import mujoco.viewer

        if self._viewer is None:
            self._viewer = mujoco.viewer.launch_passive(twin.model, twin.data)
            self._start = (time.monotonic(), twin.now())
        ahead = (twin.now() - self._start[1]) - (time.monotonic() - self._start[0])
        if ahead > 0:
            time.sleep(ahead)
        self._viewer.sync()

    def close(self):
        if self._viewer is not None:
            self._viewer.close()
            self._viewer = None
