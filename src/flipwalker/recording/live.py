"""The recording's topics served live over the Foxglove WebSocket protocol (foxglove-sdk), loopback by
default: open Foxglove, "Open connection", "Foxglove WebSocket", ws://127.0.0.1:PORT.

For the server (`flipwalker serve --foxglove`, to come): build the Controller over a `Recorder`'s tap,
hand the Recorder a `LiveServer`, and call the Recorder once per gait tick with the twin (or with None on
the real robot: no ground truth, no camera).
"""

from __future__ import annotations

from flipwalker.recording.channels import Frame

DEFAULT_PORT = 8765  # Foxglove's own default for a WebSocket connection


class LiveServer:
    """A Foxglove WebSocket server on host:port (port 0: a free one, see `.port`); publish(frame) sends one
    Frame to every subscribed client."""

    camera = True

    def __init__(self, port: int = DEFAULT_PORT, host: str = "127.0.0.1", name: str = "flipwalker"):
        import foxglove

        from flipwalker.recording.topics import Topics

        if isinstance(port, bool) or not isinstance(port, int) or not 0 <= port <= 65535:
            raise ValueError(f"port {port!r}: allowed an integer in 0..65535 (0 = a free one)")
        self._context = foxglove.Context()
        self._server = foxglove.start_server(name=name, host=host, port=port, context=self._context)
        self.host = host
        self._topics = Topics(self._context)

    @property
    def port(self) -> int:
        return self._server.port

    @property
    def url(self) -> str:
        return f"ws://{self.host}:{self.port}"

    def publish(self, frame: Frame) -> None:
        self._topics.log(frame)

    def close(self) -> None:
        self._server.stop()
