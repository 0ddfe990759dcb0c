"""What the HTTP app talks to: the twin (through a TwinRunner) or a real robot (through its own API).

Both offer the same async surface, so `app.py` has one code path and `--robot URL` changes nothing else:
command(obj) and outcome(id) answer (HTTP status, JSON body); status() the telemetry record; stream() the
camera as (media type, async iterator of multipart bytes); start() and close() at the app's start and end.
A RobotBackend with a recorder (`serve --robot URL --log/--foxglove`) follows the robot's /api/events and
logs each telemetry record (recording.served.RobotLog) and the commands it forwards with their outcomes.
"""

import asyncio
import json
import sys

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


MAX_REPLY_BYTES = 64 * 1024  # a robot's JSON answer is a few hundred bytes: more is no answer of the firmware's
MAX_REPLY_DEPTH = 16  # its records nest three deep
ROBOT_STATUSES = frozenset((200, 202, 400, 403, 404, 405, 408, 409, 413, 415, 429, 503))  # what the firmware
# answers and this server passes on as it came; a 401 is about our token (502 with why), anything else 502


def _depth(value) -> int:
    """How deep `value` (parsed JSON) nests, counted without recursion."""
    deepest, todo = 0, [(value, 1)]
    while todo:
        node, level = todo.pop()
        if isinstance(node, (dict, list)):
            deepest = max(deepest, level)
            todo.extend((child, level + 1) for child in (node.values() if isinstance(node, dict) else node))
    return deepest


def _no_constant(name):
    raise ValueError("%s is not JSON" % name)


def _finite(text):
    value = float(text)
    if value != value or value in (float("inf"), float("-inf")):
        raise ValueError("%s is out of a float's range" % text[:20])
    return value


def robot_reply(where: str, code: int, raw: bytes) -> dict:
    """The JSON object a robot answered `where` with, checked: strict JSON (no NaN), an object, nested at
    most MAX_REPLY_DEPTH deep, with a status the firmware sends. BackendError 502 with the reason else."""
    try:
        body = json.loads(raw.decode("utf-8"), parse_constant=_no_constant, parse_float=_finite)
    except (ValueError, RecursionError) as error:
        why = "nesting too deep" if isinstance(error, RecursionError) else "non-JSON (%s)" % str(error)[:60]
        raise BackendError(502, "robot answered %s with %s, HTTP %d" % (where, why, code)) from None
    if not isinstance(body, dict):
        raise BackendError(502, "robot answered %s with JSON that is no object, HTTP %d" % (where, code))
    if _depth(body) > MAX_REPLY_DEPTH:
        raise BackendError(502, "robot answered %s with JSON nested over %d deep" % (where, MAX_REPLY_DEPTH))
    if code == 401:  # the robot's token, not the panel's: never pass it on as a 401
        error = body.get("error")
        raise BackendError(502, "the robot refused our token (check --robot-token): %s"
                           % (error if isinstance(error, str) else "no reason given"))
    if code not in ROBOT_STATUSES:
        raise BackendError(502, "robot answered %s with HTTP %d, which its firmware never sends" % (where, code))
    return body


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
            recorder.on_stop = self._recording_stopped

    def _recording_stopped(self, line):
        """The MCAP file ended early (a full disk): its line, what it holds and why, kept and on stderr."""
        self.recording_error = line
        print("warning: " + line, file=sys.stderr, flush=True)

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
        """(status, JSON object) of the robot's answer, read up to MAX_REPLY_BYTES and checked (robot_reply)."""
        where = "%s %s" % (method, path)
        try:
            async with self.client.stream(method, path, **kwargs) as response:
                raw = bytearray()
                async for chunk in response.aiter_bytes():
                    raw += chunk
                    if len(raw) > MAX_REPLY_BYTES:
                        raise BackendError(502, "robot answered %s with over %d bytes: no answer of its firmware"
                                           % (where, MAX_REPLY_BYTES))
        except httpx.HTTPError as error:
            raise BackendError(502, "robot at %s unreachable: %s" % (self.url, str(error) or type(error).__name__))
        return response.status_code, robot_reply(where, response.status_code, bytes(raw))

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
