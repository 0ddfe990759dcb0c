"""What the HTTP app talks to: the twin (through a TwinRunner) or a real robot (through its own API).

Both offer the same async surface, so `app.py` has one code path and `--robot URL` changes nothing else:
command(obj) and outcome(id) answer (HTTP status, JSON body); status() the telemetry record; stream() the
camera as (media type, async iterator of multipart bytes); start() and close() at the app's start and end.
A RobotBackend with a recorder (`serve --robot URL --log/--foxglove`) follows the robot's /api/events and
logs each telemetry record (recording.served.RobotLog) and the commands it forwards with their outcomes.
"""

import asyncio
import json

import httpx
from anyio import to_thread

from flipwalker import protocol


class BackendError(Exception):
    """The body behind the API cannot answer (robot unreachable, camera down): HTTP `code` with `message`."""

    def __init__(self, code, message):
        super().__init__(message)
        self.code, self.message = code, message


class TwinBackend:
    """The API over a TwinRunner; blocking calls go to worker threads so the event loop never waits on the lock."""

    twin = True

    def __init__(self, runner):
        self.runner = runner

    async def start(self):
        """Nothing: the runner was started when it was built (its recorder with it)."""

    async def command(self, obj, holder=None):
        """The controller's answer; 503 while the twin cannot run it (stop and estop are always taken)."""
        trouble = self.runner.trouble()
        if trouble and not (isinstance(obj, dict) and obj.get("cmd") in ("stop", "estop")):
            raise BackendError(503, "the twin is unhealthy, so commands are refused: " + trouble)
        return await to_thread.run_sync(self.runner.answer, obj, holder)

    async def outcome(self, command_id):
        return protocol.http_outcome(command_id, await to_thread.run_sync(self.runner.outcome, command_id))

    async def status(self):
        return await to_thread.run_sync(self.runner.telemetry)

    async def state(self):
        return await to_thread.run_sync(self.runner.state)

    async def reset(self, seed):
        try:
            await to_thread.run_sync(self.runner.reset, seed)
        except ValueError as error:
            raise BackendError(400, str(error))

    async def stream(self, camera="onboard"):
        if self.runner.camera_error and self.runner.frame(camera)[1] is None:
            raise BackendError(503, "camera unavailable: " + self.runner.camera_error)
        return protocol.MJPEG_TYPE, self._frames(camera)

    async def _frames(self, camera):
        runner = self.runner
        runner.watch(camera)
        try:
            last = 0
            while True:
                sequence, jpeg = runner.frame(camera)
                if jpeg is not None and sequence != last:
                    last = sequence
                    yield protocol.mjpeg_part(jpeg)
                else:
                    yield b""  # nothing new yet: a tick for the app (see app.until)
                await asyncio.sleep(0.5 / runner.fps)
        finally:
            runner.unwatch(camera)

    async def close(self):
        await to_thread.run_sync(self.runner.close)


class RobotBackend:
    """The same API forwarded to a real robot at `url` (its firmware serves protocol.ROUTES)."""

    twin = False
    OUTCOME_POLL_S = 0.5  # how often a recording asks the robot for the outcomes it has not seen yet

    def __init__(self, url, token=None, timeout=5.0, recorder=None):
        headers = {"Authorization": "Bearer " + token} if token else {}
        self.url = url.rstrip("/")
        self.client = httpx.AsyncClient(base_url=self.url, headers=headers, timeout=timeout)
        self.recorder, self.recording_error = recorder, None
        self._task = self._robot = self._commands = None
        if recorder is not None:
            from flipwalker.recording.served import CommandLog, RobotLog

            self._robot, self._commands = RobotLog(recorder), CommandLog(recorder)

    async def start(self):
        """With a recorder: follow the robot's telemetry in the background (it reconnects when cut off)."""
        if self.recorder is not None:
            self._task = asyncio.create_task(self._record())

    async def _record(self):
        polled = 0.0
        while True:
            try:
                async with self.client.stream("GET", "/api/events", timeout=httpx.Timeout(5.0, read=None)) as events:
                    if events.status_code != 200:
                        raise ValueError("the robot answered /api/events with HTTP %d" % events.status_code)
                    async for line in events.aiter_lines():
                        if not line.startswith("data:"):
                            continue
                        self._robot.telemetry(json.loads(line[5:]))
                        now = asyncio.get_running_loop().time()
                        if self._commands.pending and now - polled >= self.OUTCOME_POLL_S:
                            polled = now
                            for command_id in list(self._commands.pending):
                                await self.outcome(command_id)
            except asyncio.CancelledError:
                raise
            except (httpx.HTTPError, BackendError, ValueError, KeyError, TypeError) as error:
                self.recording_error = "robot telemetry: %s" % (str(error) or type(error).__name__)
            await asyncio.sleep(1.0)  # cut off: try again

    async def _request(self, method, path, **kwargs):
        try:
            response = await self.client.request(method, path, **kwargs)
        except httpx.HTTPError as error:
            raise BackendError(502, "robot at %s unreachable: %s" % (self.url, str(error) or type(error).__name__))
        try:
            body = response.json()
        except ValueError:
            raise BackendError(502, "robot answered %s %s with non-JSON (HTTP %d)"
                               % (method, path, response.status_code))
        if response.status_code == 401:  # the robot's token, not the panel's: never pass it on as a 401
            raise BackendError(502, "the robot refused our token (check --robot-token): %s" % body.get("error"))
        return response.status_code, body

    async def command(self, obj, holder=None):
        """Forwarded as it came (the robot sees this server as the lease's holder)."""
        code, body = await self._request("POST", "/api/command", content=json.dumps(obj),
                                         headers={"Content-Type": "application/json"})
        if self._commands is not None and "status" in body:
            self._commands.answered(obj, body)
        return code, body

    async def outcome(self, command_id):
        code, body = await self._request("GET", "/api/command/%d" % command_id)
        if self._commands is not None:
            if code == 404:
                self._commands.pending.pop(command_id, None)
            elif code == 200:
                self._commands.seen(body)
        return code, body

    async def status(self):
        code, body = await self._request("GET", "/api/status")
        if code != 200:
            raise BackendError(502, "robot answered /api/status with HTTP %d: %s" % (code, body))
        return body

    async def stream(self, camera="onboard"):
        if camera != "onboard":
            raise BackendError(404, "camera %r: a robot has only its onboard camera (chase is twin only)" % camera)
        try:
            request = self.client.build_request("GET", "/stream", timeout=None)
            response = await self.client.send(request, stream=True, follow_redirects=True)
        except httpx.HTTPError as error:
            why = str(error) or type(error).__name__
            raise BackendError(502, "robot camera at %s unreachable: %s" % (self.url, why))
        if response.status_code != 200:
            await response.aclose()
            raise BackendError(502, "robot camera answered HTTP %d" % response.status_code)

        async def passthrough():
            try:
                async for chunk in response.aiter_raw():
                    yield chunk
            finally:
                await response.aclose()

        return response.headers.get("content-type", protocol.MJPEG_TYPE), passthrough()

    async def close(self):
        if self._task is not None:
            self._task.cancel()
            try:
                await self._task
            except asyncio.CancelledError:
                pass
        if self.recorder is not None:
            self.recorder.close()
        await self.client.aclose()
