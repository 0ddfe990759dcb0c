"""The recording's topics served live over the Foxglove WebSocket protocol (foxglove-sdk, behind our own front:
recording.front), loopback by default: open Foxglove, "Open connection", "Foxglove WebSocket",
ws://127.0.0.1:PORT/?token=TOKEN (the URL `serve --foxglove` prints).

What `flipwalker serve --foxglove` does (server/runner.py; the robot's telemetry: recording/served.py):

    live = LiveServer(port)                       # or open_recorder(live_port=port, mcap=...)
    recorder = Recorder([live])
    body = recorder.tap(twin)                     # the gait and the controller talk to the twin through it
    controller = Controller(body, Sequencer(body, geometry=...))
    recorder.follow(controller.sequencer)
    each gait tick, under the twin's lock:  controller.tick(); twin.step(n); recorder(twin)
    each answered command:                  recorder.note("Info", "#%d %s: %s" % (id, cmd, status))
    on shutdown:                            recorder.close()

On the real robot call recorder(None) over a tap of its body: no ground truth and no camera. The recorder
renders the onboard camera in the thread that calls it (camera_hz=0 leaves that to the server's camera
thread); close() frees that GL context, so call it from the same thread.
"""

from __future__ import annotations

from flipwalker.recording.channels import Frame

DEFAULT_PORT = 8765  # Foxglove's own default for a WebSocket connection


class LiveServer:
    """A Foxglove WebSocket server on host:port (port 0: a free one, see `.port`) behind recording.front: a
    client needs `token` (None: a new one, see `.token`; `.url` carries it) and no Origin or an allowed one
    (front.allowed_origin, plus `origins`); publish(frame) sends one Frame to every subscribed client."""

    camera = True

    def __init__(self, port: int = DEFAULT_PORT, host: str = "127.0.0.1", name: str = "flipwalker",
                 token: str | None = None, origins=()):
        import secrets

        import foxglove

        from flipwalker.recording.front import Front, certificate
        from flipwalker.recording.topics import Topics

        if isinstance(port, bool) or not isinstance(port, int) or not 0 <= port <= 65535:
            raise ValueError(f"port {port!r}: allowed an integer in 0..65535 (0 = a free one)")
        cert, key = certificate()
        self._context = foxglove.Context()
        self._server = foxglove.start_server(name=name, host="127.0.0.1", port=0, context=self._context,
                                             tls_cert=cert, tls_key=key)
        try:
            self._front = Front(host, port, self._server.port, cert, token or secrets.token_urlsafe(24), origins)
        except OSError:
            self._server.stop()
            raise
        self.host, self.token = host, self._front.token
        self._topics = Topics(self._context)

    @property
    def port(self) -> int:
        return self._front.port

    @property
    def behind_port(self) -> int:
        """The loopback port of foxglove-sdk's own server behind the front (TLS, no token check): what a
        client that skips the front would reach; the front's tests check it refuses browsers."""
        return self._server.port

    @property
    def url(self) -> str:
        return f"ws://{self.host}:{self.port}/?token={self.token}"

    def publish(self, frame: Frame) -> None:
        self._topics.log(frame)

    def close(self) -> None:
        self._front.close()
        self._server.stop()
