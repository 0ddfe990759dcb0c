"""In a real Chromium: a web page of another origin reads nothing from `--foxglove`'s port (no token; the
token but a foreign Origin; the SDK's server behind it), and a page of this machine with the token does."""

import http.server
import threading

import pytest

from flipwalker.recording.live import LiveServer

PROBE = """async ([url, protocol]) => await new Promise(done => {
  const ws = new WebSocket(url, protocol); let bytes = 0, opened = false;
  ws.binaryType = "arraybuffer";
  ws.onopen = () => { opened = true; };
  ws.onmessage = e => { bytes += typeof e.data === "string" ? e.data.length : e.data.byteLength; };
  ws.onclose = () => done({opened, bytes});
  setTimeout(() => { ws.close(); done({opened, bytes}); }, 2000);
})"""


@pytest.fixture(scope="module")
def live():
    server = LiveServer(port=0)
    yield server
    server.close()


def page_at(browser, host):
    """A blank page whose origin is http://HOST:port (a throwaway HTTP server)."""
    class Blank(http.server.BaseHTTPRequestHandler):
        def do_GET(self):
            body = b"<!doctype html><title>elsewhere</title>"
            self.send_response(200)
            self.send_header("Content-Type", "text/html")
            self.send_header("Content-Length", str(len(body)))
            self.end_headers()
            self.wfile.write(body)

        def log_message(self, *args):
            pass

    httpd = http.server.ThreadingHTTPServer((host, 0), Blank)
    threading.Thread(target=httpd.serve_forever, daemon=True).start()
    page = browser.new_page()
    page.goto(f"http://{host}:{httpd.server_address[1]}/")
    return page, httpd


def test_a_foreign_page_reads_nothing_and_a_local_one_with_the_token_does(browser, live):
    front = f"ws://127.0.0.1:{live.port}/"
    page, httpd = page_at(browser, "127.0.0.2")  # loopback, but not an allowed origin
    try:
        assert page.evaluate(PROBE, [front, "foxglove.sdk.v1"]) == {"opened": False, "bytes": 0}
        assert page.evaluate(PROBE, [live.url, "foxglove.sdk.v1"]) == {"opened": False, "bytes": 0}
        behind = f"wss://127.0.0.1:{live.behind_port}/"
        assert page.evaluate(PROBE, [behind, "foxglove.sdk.v1"]) == {"opened": False, "bytes": 0}
    finally:
        page.close()
        httpd.shutdown()
    page, httpd = page_at(browser, "127.0.0.1")
    try:
        for protocol in ("foxglove.sdk.v1", "foxglove.websocket.v1"):
            seen = page.evaluate(PROBE, [live.url, protocol])
            assert seen["opened"] and seen["bytes"] > 500, seen  # serverInfo and the advertised channels
    finally:
        page.close()
        httpd.shutdown()
