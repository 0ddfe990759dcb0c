"""The Foxglove port as clients reach it: our own front before foxglove-sdk's server, because that server
checks neither a token nor the page's Origin (any web page could read the camera and the poses) and accepts
only the `foxglove.sdk.v1` subprotocol (older Foxglove Studio, Lichtblick and roslibjs-foxglove offer only
`foxglove.websocket.v1`, the same protocol under its first name).

A client connects to ws://HOST:PORT/?token=TOKEN (or sends `Authorization: Bearer TOKEN`), offering either
subprotocol, from no Origin (a desktop app, a script) or an allowed one. The front checks the handshake,
then relays the connection byte for byte to the SDK's server, naming the subprotocol each side expects.
The SDK's server listens on a free loopback port, wss only, with a certificate made for this run and known
to the front alone: a browser refuses it, so a web page cannot go round the front. TLS authenticates the
server only, so another local process that ignores the certificate could still reach it.
"""

from __future__ import annotations

import asyncio
import hmac
import ssl
import threading
from urllib.parse import parse_qs, urlsplit

SUBPROTOCOLS = ("foxglove.sdk.v1", "foxglove.websocket.v1")  # the SDK's name first: it is the one it speaks
ORIGINS = ("https://app.foxglove.dev", "https://studio.foxglove.dev", "file://", "null")  # besides loopback
LOOPBACK_HOSTS = ("localhost", "127.0.0.1", "::1")
HANDSHAKE_S = 5.0  # a client that has not sent its handshake by then is dropped
HEAD_BYTES = 16384  # the most a handshake (or the SDK's answer) may take
CONNECTIONS = 32  # clients at once; a Foxglove layout opens one


def allowed_origin(origin: str | None, extra=()) -> bool:
    """No Origin (not a browser), a page on this machine, Foxglove's own app, or one the user named."""
    if origin is None or origin in ORIGINS or origin in extra:
        return True
    try:
        parts = urlsplit(origin)
        return parts.scheme in ("http", "https") and parts.hostname in LOOPBACK_HOSTS
    except ValueError:  # not a URL at all
        return False


def head(raw: bytes) -> tuple[str, dict]:
    """(the request or status line, {lower-case header name: value}) of an HTTP head."""
    lines = raw.decode("latin-1").split("\r\n")
    headers = {}
    for line in lines[1:]:
        name, sep, value = line.partition(":")
        if sep:
            headers[name.strip().lower()] = value.strip()
    return lines[0], headers


def refusal(request: bytes, token: str, origins=()) -> tuple[int, str, str | None]:
    """(status, reason, chosen subprotocol) of a client's handshake: 101 and the subprotocol to answer with,
    or the error status and a sentence for a person."""
    line, headers = head(request)
    method, _, rest = line.partition(" ")
    target = rest.rpartition(" ")[0]
    if method != "GET" or headers.get("upgrade", "").lower() != "websocket":
        return 400, "a Foxglove WebSocket port: connect with a WebSocket client (Foxglove: Open connection)", None
    given = parse_qs(urlsplit(target).query).get("token", [""])[0]
    bearer = headers.get("authorization", "")
    given = bearer[7:].strip() if bearer[:7].lower() == "bearer " else given
    if not hmac.compare_digest(given.encode(), token.encode()):
        return 401, "the token is missing or wrong: connect to ws://HOST:PORT/?token=TOKEN (serve prints it)", None
    if not allowed_origin(headers.get("origin"), origins):
        return 403, f"Origin {headers['origin']} is not allowed (serve --foxglove-origin adds one)", None
    offered = [p.strip() for p in headers.get("sec-websocket-protocol", "").split(",")]
    chosen = next((p for p in SUBPROTOCOLS if p in offered), None)
    if chosen is None:
        return 400, "offer the subprotocol foxglove.sdk.v1 or foxglove.websocket.v1", None
    return 101, "", chosen


def rewritten(raw: bytes, protocol: str, target: str | None = None) -> bytes:
    """An HTTP head with its Sec-WebSocket-Protocol set to `protocol` (and its request target replaced and
    any Authorization left out, when `target` is given: the token stays at the front)."""
    lines = raw.decode("latin-1").split("\r\n")
    if target is not None:
        method, _, rest = lines[0].partition(" ")
        lines[0] = f"{method} {target} {rest.rpartition(' ')[2]}"
    kept = [line for line in lines[1:] if line and not line.lower().startswith(("sec-websocket-protocol:",
                                                                                   "authorization:"))]
    return "\r\n".join([lines[0], *kept, f"Sec-WebSocket-Protocol: {protocol}", "", ""]).encode("latin-1")


def answer(status: int, text: str) -> bytes:
    reason = {400: "Bad Request", 401: "Unauthorized", 403: "Forbidden", 431: "Request Header Fields Too Large",
              502: "Bad Gateway", 503: "Service Unavailable"}[status]
    body = (text + "\n").encode()
    return (f"HTTP/1.1 {status} {reason}\r\nContent-Type: text/plain; charset=utf-8\r\nContent-Length: {len(body)}"
            f"\r\nConnection: close\r\n\r\n").encode() + body


class Front:
    """Listens on host:port (0: a free one, see `.port`) in a thread of its own and relays every admitted
    client to the wss server on 127.0.0.1:backend_port whose certificate is `cert_pem`."""

    def __init__(self, host: str, port: int, backend_port: int, cert_pem: bytes, token: str, origins=()):
        self.token, self.origins, self._backend = token, tuple(origins), backend_port
        self._tls = ssl.create_default_context(cadata=cert_pem.decode())
        self._open = 0
        self._loop = asyncio.new_event_loop()  # its own, in its own thread: the caller's may be running one
        self._thread = threading.Thread(target=self._loop.run_forever, name="foxglove-front", daemon=True)
        self._thread.start()
        try:
            self._server = asyncio.run_coroutine_threadsafe(
                asyncio.start_server(self._client, host, port, limit=HEAD_BYTES), self._loop).result(timeout=5)
        except BaseException:
            self._halt()
            raise
        self.port = self._server.sockets[0].getsockname()[1]

    def close(self) -> None:
        """Stop listening and drop every relayed connection."""
        async def stop():
            self._server.close()
            for task in asyncio.all_tasks() - {asyncio.current_task()}:
                task.cancel()

        asyncio.run_coroutine_threadsafe(stop(), self._loop).result(timeout=5)
        self._halt()

    def _halt(self) -> None:
        self._loop.call_soon_threadsafe(self._loop.stop)
        self._thread.join(timeout=5)
        self._loop.close()

    async def _client(self, reader, writer) -> None:
        self._open += 1
        try:
            if self._open > CONNECTIONS:
                writer.write(answer(503, f"at most {CONNECTIONS} Foxglove clients at once"))
                return
            try:
                request = await asyncio.wait_for(reader.readuntil(b"\r\n\r\n"), HANDSHAKE_S)
            except asyncio.LimitOverrunError:
                writer.write(answer(431, f"a handshake of at most {HEAD_BYTES} bytes"))
                return
            status, reason, protocol = refusal(request, self.token, self.origins)
            if status != 101:
                writer.write(answer(status, reason))
                return
            await self._relay(request, protocol, reader, writer)
        except (asyncio.IncompleteReadError, asyncio.TimeoutError, ConnectionError, ssl.SSLError):
            pass
        finally:
            self._open -= 1
            writer.close()

    async def _relay(self, request: bytes, protocol: str, reader, writer) -> None:
        """The handshake on to the SDK's server under its subprotocol, its answer back under the client's,
        then every byte both ways until either side closes."""
        target = urlsplit(head(request)[0].split(" ")[1]).path or "/"
        try:
            up_reader, up_writer = await asyncio.open_connection("127.0.0.1", self._backend, ssl=self._tls,
                                                                 server_hostname="127.0.0.1", limit=HEAD_BYTES)
        except OSError as error:
            writer.write(answer(502, f"the Foxglove server behind this port is not answering: {error}"))
            return
        try:
            up_writer.write(rewritten(request, SUBPROTOCOLS[0], target))
            reply = await asyncio.wait_for(up_reader.readuntil(b"\r\n\r\n"), HANDSHAKE_S)
            writer.write(rewritten(reply, protocol) if reply.startswith(b"HTTP/1.1 101") else reply)
            await asyncio.gather(_pipe(reader, up_writer), _pipe(up_reader, writer))
        finally:
            up_writer.close()


async def _pipe(reader, writer) -> None:
    """Copy until end of stream, then close the other side's writing half."""
    try:
        while data := await reader.read(65536):
            writer.write(data)
            await writer.drain()
    finally:
        if writer.can_write_eof():
            writer.write_eof()
        else:
            writer.close()


def certificate() -> tuple[bytes, bytes]:
    """(certificate, PKCS#8 key), PEM: a self-signed one for 127.0.0.1, made for this run."""
    import datetime
    import ipaddress

    from cryptography import x509
    from cryptography.hazmat.primitives import hashes, serialization
    from cryptography.hazmat.primitives.asymmetric import ec
    from cryptography.x509.oid import NameOID

    key = ec.generate_private_key(ec.SECP256R1())
    name = x509.Name([x509.NameAttribute(NameOID.COMMON_NAME, "flipwalker foxglove (this run)")])
    now = datetime.datetime.now(datetime.timezone.utc)
    cert = (x509.CertificateBuilder().subject_name(name).issuer_name(name).public_key(key.public_key())
            .serial_number(x509.random_serial_number()).not_valid_before(now - datetime.timedelta(minutes=5))
            .not_valid_after(now + datetime.timedelta(days=365))
            .add_extension(x509.SubjectAlternativeName([x509.IPAddress(ipaddress.ip_address("127.0.0.1"))]),
                           critical=False)
            .add_extension(x509.BasicConstraints(ca=True, path_length=None), critical=True)
            .sign(key, hashes.SHA256()))
    return (cert.public_bytes(serialization.Encoding.PEM),
            key.private_bytes(serialization.Encoding.PEM, serialization.PrivateFormat.PKCS8,
                              serialization.NoEncryption()))
