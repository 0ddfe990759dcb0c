"""The Foxglove port's front (recording.front): a client needs the token, no Origin or an allowed one, and
either subprotocol name; the SDK's own server behind it takes nothing a browser would send."""

import ssl

import pytest
from websockets.exceptions import InvalidHandshake, InvalidStatus
from websockets.sync.client import connect

from flipwalker.recording.front import SUBPROTOCOLS, allowed_origin, refusal
from flipwalker.recording.live import LiveServer
from foxglove_client import control

TOKEN = "front-test-token"


@pytest.fixture(scope="module")
def live():
    server = LiveServer(port=0, token=TOKEN, origins=("https://lichtblick.example.org",))
    yield server
    server.close()


def refused(url, **kwargs):
    """The status and body of a refused handshake."""
    with pytest.raises(InvalidStatus) as caught:
        connect(url, open_timeout=5, **kwargs).close()
    return caught.value.response.status_code, caught.value.response.body.decode()


def base(live):
    return f"ws://127.0.0.1:{live.port}/"


@pytest.mark.parametrize("protocol", SUBPROTOCOLS)
def test_each_subprotocol_name_connects_and_is_answered_with_its_own(live, protocol):
    with connect(live.url, subprotocols=[protocol], open_timeout=5) as ws:
        assert ws.subprotocol == protocol
        assert control(ws, "serverInfo")["metadata"]["fg-library"].startswith("foxglove-sdk")
        assert control(ws, "advertise")["channels"]


def test_the_token_may_come_as_a_bearer_header(live):
    with connect(base(live), subprotocols=[SUBPROTOCOLS[1]], open_timeout=5,
                 additional_headers={"Authorization": "Bearer " + TOKEN}) as ws:
        assert "name" in control(ws, "serverInfo")


@pytest.mark.parametrize("query", ["", "?token=", "?token=front-test-tokem", "?token=front-test-token-and-more"])
def test_no_token_or_a_wrong_one_is_401(live, query):
    status, body = refused(base(live) + query, subprotocols=list(SUBPROTOCOLS))
    assert status == 401 and "?token=TOKEN" in body


def test_a_page_of_another_origin_is_403_even_with_the_token(live):
    status, body = refused(live.url, subprotocols=list(SUBPROTOCOLS), origin="https://attacker.example")
    assert status == 403 and "--foxglove-origin" in body
    for origin in ("http://127.0.0.1:5173", "https://app.foxglove.dev", "https://lichtblick.example.org"):
        with connect(live.url, subprotocols=list(SUBPROTOCOLS), origin=origin, open_timeout=5) as ws:
            assert "name" in control(ws, "serverInfo")


def test_no_subprotocol_or_another_is_400_in_one_sentence(live):
    for offered in (None, ["graphql-ws"]):
        status, body = refused(live.url, subprotocols=offered)
        assert status == 400 and "foxglove.websocket.v1" in body


def test_the_sdk_server_behind_takes_no_plain_websocket_and_no_untrusted_tls(live):
    behind = live.behind_port
    assert behind != live.port
    with pytest.raises((InvalidHandshake, OSError, EOFError)):
        connect(f"ws://127.0.0.1:{behind}/", subprotocols=[SUBPROTOCOLS[0]], open_timeout=5).close()
    with pytest.raises(ssl.SSLCertVerificationError):  # what a browser checks: no trusted certificate
        connect(f"wss://127.0.0.1:{behind}/", subprotocols=[SUBPROTOCOLS[0]], open_timeout=5).close()


def test_handshakes_are_judged_on_their_parts():
    hello = "GET /?token=t HTTP/1.1\r\nHost: x\r\nUpgrade: websocket\r\nSec-WebSocket-Protocol: {}\r\n{}\r\n"
    assert refusal(hello.format("foxglove.websocket.v1, foxglove.sdk.v1", "").encode(), "t")[2] == "foxglove.sdk.v1"
    assert refusal(hello.format("foxglove.websocket.v1", "").encode(), "t")[2] == "foxglove.websocket.v1"
    assert refusal(b"POST / HTTP/1.1\r\nHost: x\r\n\r\n", "t")[0] == 400
    assert refusal(hello.format("foxglove.sdk.v1", "Origin: http://localhost.attacker.example\r\n").encode(),
                   "t")[0] == 403
    assert [allowed_origin(o) for o in (None, "null", "http://[::1]:8080", "http://localhost", "ftp://localhost",
                                        "http://127.0.0.2", "http://[zz", "https://app.foxglove.dev.example")] == \
        [True, True, True, True, False, False, False, False]


def test_a_port_that_is_taken_is_refused_and_leaves_nothing_open(live):
    with pytest.raises(OSError):
        LiveServer(port=live.port, token=TOKEN)
