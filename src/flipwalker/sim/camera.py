"""The robot's onboard camera, rendered offscreen so that the physics never waits for a picture.

A 320 x 240 robot camera needs no shadows, reflections or multisampling: without them a frame takes about
11 ms on software GL instead of about 110 ms with the model's full visual quality (4096 px shadow map, 4x
multisampling). The scene is copied under `twin.lock` (well under a millisecond) and rendered outside it.
A renderer's GL context belongs to the thread that made it, so make one per rendering thread.
"""

import io

import mujoco

CAMERA = "onboard"


def encode_jpeg(frame, quality=80):
    """JPEG bytes of an (H, W, 3) uint8 frame, with Pillow: what /stream serves and a recording keeps."""
    from PIL import Image

    buffer = io.BytesIO()
    Image.fromarray(frame).save(buffer, "JPEG", quality=quality)
    return buffer.getvalue()


def lean_renderer(model, width, height):
    """A mujoco.Renderer without shadows, reflections or multisampling (about 10x faster on software GL)."""
    quality = model.vis.quality
    samples, quality.offsamples = quality.offsamples, 0  # read when the GL context is made
    try:
        renderer = mujoco.Renderer(model, height, width)
    finally:
        quality.offsamples = samples
    for flag in (mujoco.mjtRndFlag.mjRND_SHADOW, mujoco.mjtRndFlag.mjRND_REFLECTION):
        renderer.scene.flags[flag] = 0
    return renderer


class OnboardCamera:
    """Frames of the twin's onboard camera, as uint8 (height, width, 3) arrays."""

    def __init__(self, twin, width=320, height=240):
        self.renderer = lean_renderer(twin.model, width, height)
        self.twin = twin

    def frame(self):
        """The camera's view now."""
        with self.twin.lock:
            self.renderer.update_scene(self.twin.data, camera=self.twin.prefix + CAMERA)
        return self.renderer.render()

    def close(self):
        """Free the GL context; call it from the thread that rendered."""
        self.renderer.close()
