"""The panel's web server (``alpha69 panel``): the page and its assets from the package
(``sim/panel/static``, nothing from elsewhere), the run's snapshots as server-sent events, and
the page's commands as JSON POSTs, on the standard library's threading HTTP server.

It binds to the loopback address unless told otherwise (the panel has no login: another
machine may reach it only with ``--allow-remote``), answers a request for another host name
with 403 while it is on the loopback (a web page elsewhere cannot reach it through a name that
points here), takes commands only as ``application/json`` (a form on another site cannot post
one), and answers every bad request with a 4xx status and one line in its log, never a
traceback.

Routes: ``GET /`` the page; ``GET /static/NAME`` its assets; ``GET /api/options`` what may be
chosen; ``GET /api/program`` the loaded program (ROM listing or patch units); ``GET
/api/state`` the newest snapshot; ``GET /api/events`` the snapshots as they come; ``POST
/api/control`` a command (``{"action": "run" | "pause" | "step" | "speed" | "upset" |
"fly", ...}``).
"""

from __future__ import annotations

import ipaddress
import json
import socket
import sys
import threading
from http import HTTPStatus
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path
from urllib.parse import urlsplit

from alpha69.errors import UserError, clip
from alpha69.sim.panel.flight import (MANEUVER_NAMES, TURBULENCE_NAMES, flight_conditions)
from alpha69.sim.panel.protocol import check_command

__all__ = ["PanelServer", "check_host", "STATIC"]

STATIC = Path(__file__).with_name("static")
TYPES = {".html": "text/html; charset=utf-8", ".js": "text/javascript; charset=utf-8",
         ".css": "text/css; charset=utf-8", ".svg": "image/svg+xml", ".png": "image/png"}
MAX_BODY = 16 * 1024
MAX_STREAMS = 16
LOOPBACK_NAMES = ("localhost",)


def check_host(host: str, allow_remote: bool) -> None:
    """Refuse to bind ``host`` unless it is a loopback address or ``allow_remote``."""
    if allow_remote:
        return
    if host in LOOPBACK_NAMES:
        return
    try:
        loop = ipaddress.ip_address(host.strip("[]")).is_loopback
    except ValueError:
        loop = False
    if not loop:
        raise UserError(f"--host {clip(host)}: not a loopback address; the panel has no login, "
                        "so serving it to other machines needs --allow-remote")


class _Handler(BaseHTTPRequestHandler):
    server_version = "alpha69-panel"
    protocol_version = "HTTP/1.1"

    # --- answers -----------------------------------------------------------------------------
    def _send(self, status: int, body: bytes, ctype: str, extra: dict | None = None) -> None:
        self.send_response(status)
        self.send_header("Content-Type", ctype)
        self.send_header("Content-Length", str(len(body)))
        self.send_header("Cache-Control", "no-store")
        self.send_header("X-Content-Type-Options", "nosniff")
        for k, v in (extra or {}).items():
            self.send_header(k, v)
        self.end_headers()
        if self.command != "HEAD":
            self.wfile.write(body)

    def _json(self, status: int, obj) -> None:
        body = (obj if isinstance(obj, str) else json.dumps(obj)).encode()
        self._send(status, body, "application/json")

    def _error(self, status: int, text: str) -> None:
        self.close_connection = True
        self.server.note(f"{self.command} {clip(self.path)}: {status} {text}")
        self._json(status, {"error": text})

    def send_error(self, code, message=None, explain=None):
        """The server's own refusals (a malformed request line, a header too long), as 4xx:
        a bad request is the client's, never a 5xx."""
        if code >= 500:
            code = HTTPStatus.BAD_REQUEST
        if getattr(self, "request_version", "") != "HTTP/1.1":
            self.request_version = "HTTP/1.0"       # a status line even for a 0.9 request
        self.close_connection = True
        self.server.note(f"{self.requestline!r}: {code} {message or ''}".strip())
        try:
            body = json.dumps({"error": message or HTTPStatus(code).phrase}).encode()
            self.send_response(code, message)
            self.send_header("Content-Type", "application/json")
            self.send_header("Content-Length", str(len(body)))
            self.send_header("Connection", "close")
            self.end_headers()
            if self.command != "HEAD" and code >= 200:
                self.wfile.write(body)
        except OSError:
            pass

    def log_message(self, format, *args):        # noqa: A002 (the base class's name)
        """Quiet: only refusals are logged (``note``), one line each."""

    def __getattr__(self, name):
        if name.startswith("do_"):               # any other method: 405, not 501
            return self._not_allowed
        raise AttributeError(name)

    def _not_allowed(self):
        self._error(HTTPStatus.METHOD_NOT_ALLOWED, f"method {clip(self.command)} not allowed")

    # --- checks ------------------------------------------------------------------------------
    def _host_ok(self) -> bool:
        allowed = self.server.allowed_hosts
        if allowed is None:
            return True
        host = (self.headers.get("Host") or "").strip().lower()
        if host.startswith("["):
            name = host[:host.find("]") + 1]
        else:
            name = host.rsplit(":", 1)[0] if ":" in host else host
        if name in allowed:
            return True
        self._error(HTTPStatus.FORBIDDEN, f"host {clip(host)!r} is not this panel's")
        return False

    # --- methods -----------------------------------------------------------------------------
    def do_HEAD(self):
        self.do_GET()

    def do_GET(self):
        if not self._host_ok():
            return
        path = urlsplit(self.path).path
        runner = self.server.runner
        if path in ("/", "/index.html"):
            return self._static("index.html")
        if path.startswith("/static/"):
            return self._static(path[len("/static/"):])
        if path == "/api/options":
            return self._json(HTTPStatus.OK, self.server.options())
        if path == "/api/program":
            return self._json(HTTPStatus.OK, runner.program_json)
        if path == "/api/state":
            return self._json(HTTPStatus.OK, runner.wait_change(-1, 0)[1])
        if path == "/api/events":
            return self._events()
        self._error(HTTPStatus.NOT_FOUND, f"no such page {clip(path)!r}")

    def _static(self, name: str) -> None:
        files = self.server.static_files
        if name not in files:
            return self._error(HTTPStatus.NOT_FOUND, f"no such file {clip(name)!r}")
        path = files[name]
        self._send(HTTPStatus.OK, path.read_bytes(),
                   TYPES.get(path.suffix, "application/octet-stream"))

    def _events(self) -> None:
        srv = self.server
        if not srv.stream_slot():
            return self._error(HTTPStatus.TOO_MANY_REQUESTS,
                               f"at most {MAX_STREAMS} pages may watch at once")
        try:
            self.send_response(HTTPStatus.OK)
            self.send_header("Content-Type", "text/event-stream")
            self.send_header("Cache-Control", "no-store")
            self.send_header("Connection", "close")
            self.end_headers()
            self.close_connection = True
            self.wfile.write(b"retry: 1000\n\n")
            seq = -1
            while not srv.stopping.is_set():
                new, text = srv.runner.wait_change(seq, 1.0)
                if new == seq:
                    self.wfile.write(b": still here\n\n")      # finds a closed page
                else:
                    seq = new
                    self.wfile.write(b"data: " + text.encode() + b"\n\n")
                self.wfile.flush()
        except (BrokenPipeError, ConnectionResetError, ConnectionAbortedError, TimeoutError):
            pass                                  # the page was closed: nothing else stops
        finally:
            srv.stream_done()

    def do_POST(self):
        if not self._host_ok():
            return
        path = urlsplit(self.path).path
        if path != "/api/control":
            return self._error(HTTPStatus.NOT_FOUND, f"no such command page {clip(path)!r}")
        ctype = (self.headers.get("Content-Type") or "").split(";")[0].strip().lower()
        if ctype != "application/json":
            return self._error(HTTPStatus.UNSUPPORTED_MEDIA_TYPE,
                               "a command is a JSON object (Content-Type: application/json)")
        try:
            length = int(self.headers.get("Content-Length", ""))
        except ValueError:
            return self._error(HTTPStatus.LENGTH_REQUIRED, "a command needs a Content-Length")
        if not 0 <= length <= MAX_BODY:
            return self._error(HTTPStatus.REQUEST_ENTITY_TOO_LARGE,
                               f"a command is at most {MAX_BODY} bytes")
        raw = self.rfile.read(length)
        try:
            command = json.loads(raw.decode("utf-8"))
        except (UnicodeDecodeError, json.JSONDecodeError) as exc:
            return self._error(HTTPStatus.BAD_REQUEST, f"not JSON: {clip(str(exc))}")
        try:
            command = check_command(command, self.server.runner.feed)
            answer = self.server.runner.submit(command)
        except UserError as exc:
            return self._error(HTTPStatus.BAD_REQUEST, str(exc))
        self._json(HTTPStatus.OK, answer)


class PanelServer(ThreadingHTTPServer):
    """The server of one run (``runner``, a started ``sim.panel.runner.Runner``)."""
    daemon_threads = True
    allow_reuse_address = True

    def __init__(self, runner, host: str = "127.0.0.1", port: int = 8069,
                 allow_remote: bool = False, log=None):
        check_host(host, allow_remote)
        self.runner = runner
        self.stopping = threading.Event()
        self._log = log or (lambda text: print(text, file=sys.stderr, flush=True))
        self._streams, self._lock = 0, threading.Lock()
        self.static_files = {p.name: p for p in STATIC.iterdir() if p.suffix in TYPES}
        if ":" in host.strip("[]"):
            self.address_family = socket.AF_INET6
        try:
            super().__init__((host.strip("[]"), port), _Handler)
        except OSError as exc:
            raise UserError(f"cannot serve on {host}:{port}: {exc.strerror or exc}") from None
        self.allowed_hosts = None if allow_remote else {
            "localhost", "127.0.0.1", "[::1]", host.lower()}

    @property
    def url(self) -> str:
        host, port = self.server_address[:2]
        host = f"[{host}]" if ":" in host else host
        return f"http://{host}:{port}/"

    def note(self, text: str) -> None:
        """One line in the log (a refused request, an upset)."""
        self._log(f"panel: {text}")

    def options(self) -> dict:
        r = self.runner
        return {"machines": [{"name": m, "title": r.open_feed.titles.get(m, m), "engines": e}
                             for m, e in r.machines.items()],
                "fcs": flight_conditions(), "maneuvers": list(MANEUVER_NAMES),
                "turbulence": list(TURBULENCE_NAMES),
                "current": {k: getattr(r.choice, k) for k in
                            ("machine", "engine", "fc", "maneuver", "turbulence")}}

    def stream_slot(self) -> bool:
        with self._lock:
            if self._streams >= MAX_STREAMS:
                return False
            self._streams += 1
            return True

    def stream_done(self) -> None:
        with self._lock:
            self._streams -= 1

    def handle_error(self, request, client_address):
        """A connection that broke mid-answer is one line, never a traceback."""
        exc = sys.exc_info()[1]
        if isinstance(exc, (BrokenPipeError, ConnectionResetError, ConnectionAbortedError)):
            return                                # a page went away: nothing to say
        self.note(f"{client_address[0]}: {type(exc).__name__}: {clip(str(exc))}")

    def serve_forever(self, poll_interval: float = 0.5) -> None:
        self._serving = True
        super().serve_forever(poll_interval)

    def close(self) -> None:
        """Stop serving (if it serves: ``shutdown`` waits for ``serve_forever``) and close."""
        self.stopping.set()
        if getattr(self, "_serving", False):
            self.shutdown()
        self.server_close()
