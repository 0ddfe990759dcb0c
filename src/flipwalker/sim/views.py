"""Views of the twin from outside the robot: a third-person chase camera, and the passive MuJoCo viewer kept
to real time. (The robot's own view is sim/camera.py.)"""

import os
import sys
import time

import mujoco

from flipwalker.sim.visual import collision_option

CHASE = {"distance": 0.9, "azimuth": 120.0, "elevation": -20.0}  # m and degrees, behind and above segment a
MAX_LAG_S = 0.25  # simulated time the real-time pacing may fall behind before it stops catching up


def has_display() -> bool:
    """Whether a desktop window can open here (on Linux: DISPLAY or WAYLAND_DISPLAY is set)."""
    return not sys.platform.startswith("linux") or bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


class ChaseCamera:
    """Frames from a camera that follows segment a from behind and above, uint8 (height, width, 3); at most
    640 x 480 (the scene's offscreen buffer). At the model's full visual quality, or `lean` (no shadows,
    reflections or multisampling, as the onboard camera: the panel's live chase stream). `collision` draws the
    collision geoms the physics uses instead of the robot's look (sim.visual). Its GL context belongs to the
    thread that made it."""

    def __init__(self, twin, width=640, height=480, lean=False, collision=False):
        if lean:
            from flipwalker.sim.camera import lean_renderer

            self.renderer = lean_renderer(twin.model, width, height)
        else:
            self.renderer = mujoco.Renderer(twin.model, height, width)
        self.camera = mujoco.MjvCamera()
        self.camera.distance, self.camera.azimuth, self.camera.elevation = (
            CHASE["distance"], CHASE["azimuth"], CHASE["elevation"])
        self.twin, self._a = twin, twin.model.body(twin.prefix + "a").id
        self.option = collision_option() if collision else None

    def frame(self):
        with self.twin.lock:
            self.camera.lookat[:] = self.twin.data.xpos[self._a]
            self.renderer.update_scene(self.twin.data, camera=self.camera, scene_option=self.option)
        return self.renderer.render()

    def close(self):
        self.renderer.close()


class RealTime:
    """Keeps a loop to real time: wait() sleeps until the wall clock has caught up with `now()` (simulated
    s) since the last restart(); a loop more than MAX_LAG_S behind starts afresh instead of rushing."""

    def __init__(self, now):
        self.now = now
        self.restart()

    def restart(self):
        self._anchor = (time.perf_counter(), self.now())

    def wait(self):
        wall0, sim0 = self._anchor
        ahead = (self.now() - sim0) - (time.perf_counter() - wall0)
        if ahead > 0:
            time.sleep(ahead)
        elif ahead < -MAX_LAG_S:
            self.restart()


class PacedViewer:
    """The passive MuJoCo viewer over a twin, in real time: sync() after each step. Needs a display."""

    def __init__(self, twin):
        import mujoco.viewer

        if not has_display():
            raise RuntimeError("the MuJoCo viewer needs a desktop display (DISPLAY is not set)")
        self.viewer = mujoco.viewer.launch_passive(twin.model, twin.data)
        self.clock = RealTime(twin.now)

    def sync(self):
        self.clock.wait()
        self.viewer.sync()

    def close(self):
        self.viewer.close()


class ChaseVideo:
    """A frame hook that records the chase camera at `fps` into an MP4 at `path` (opened at the first frame)."""

    def __init__(self, path, fps=30, size=(640, 480)):
        self.path, self.fps, self.size = str(path), fps, size
        self._writer = self._camera = None
        self._next = 0.0

    def __call__(self, twin):
        if twin.now() < self._next:
            return
        self._next = twin.now() + 1.0 / self.fps
        if self._writer is None:
            import imageio.v2 as imageio

            self._writer = imageio.get_writer(self.path, fps=self.fps, macro_block_size=8)
            self._camera = ChaseCamera(twin, *self.size)
        self._writer.append_data(self._camera.frame())

    def close(self):
        if self._writer is not None:
            self._writer.close()
            self._camera.close()
            self._writer = self._camera = None


class ViewerHook:
    """A frame hook that opens the paced viewer at the first frame and syncs it every tick."""

    def __init__(self):
        self._viewer = None

    def __call__(self, twin):
        if self._viewer is None:
            self._viewer = PacedViewer(twin)
        self._viewer.sync()

    def close(self):
        if self._viewer is not None:
            self._viewer.close()
            self._viewer = None
