"""What a result ran on: flipwalker and the libraries its figures depend on. A figure holds for the set it
was measured on (requirements.lock pins it), so every --json output, report and recording carries this."""

from importlib import metadata

PACKAGES = ("flipwalker", "mujoco", "numpy")  # the code, the physics, the numbers


def versions() -> dict:
    """{"flipwalker": ..., "mujoco": ..., "numpy": ...}: each installed version, None where one is missing."""
    from flipwalker import __version__

    def installed(name):
        try:
            return metadata.version(name)
        except metadata.PackageNotFoundError:
            return __version__ if name == "flipwalker" else None

    return {name: installed(name) for name in PACKAGES}


def stamped(data: dict) -> dict:
    """`data` with "versions" added: what every --json output (CLI and benchmarks) prints."""
    return {**data, "versions": versions()}
