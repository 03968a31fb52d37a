"""``alpha69 panel`` as a person uses it (docs/panel.md): the server answers bad requests with 4xx
and one log line, refuses a non-loopback address unless asked, streams the run's states to any
number of pages; and, in a real headless Chromium (Debian's ``chromium`` and
``chromium-driver``, driven by Selenium), the alpha indicator moves with alpha, pause and step
move the PC by one instruction, an upset shows and recovers, and the screenshot of
docs/panel.md is made.

The run here is the golden model's (no build needed), paused unless a test runs it."""

from __future__ import annotations

import http.client
import json
import shutil
import os
import socket
import threading
import time
from pathlib import Path

import pytest

from alpha69 import cli
from alpha69.errors import UserError
from alpha69.sim.panel import serve
from alpha69.sim.panel.flight import Choice
from alpha69.sim.panel.server import check_host

ROOT = Path(__file__).resolve().parents[1]
# the screenshot: always made (build/), copied to docs/ with ALPHA69_SCREENSHOTS=docs
SHOT = ROOT / "build" / "docs" / "panel.png"
DOCS_SHOT = ROOT / "docs" / "panel.png"
WAIT = 90.0              # s: the most a step of a test waits for the run (a loaded machine)


@pytest.fixture(scope="module")
def panel():
    log: list[str] = []
    runner, server = serve(Choice("wnc", "golden", 3, "pullup", "none", 4.0), "127.0.0.1", 0,
                           speed=None, running=False, log=log.append)
    thread = threading.Thread(target=server.serve_forever, kwargs={"poll_interval": 0.1},
                              daemon=True)
    thread.start()
    port = server.server_address[1]
    _until(lambda: _get(port, "/api/state")[1].get("run_id") == 1, "the run to be loaded")
    yield port, runner, log
    runner.stop()
    server.close()
    runner.join(timeout=10)


def _until(cond, what: str, timeout: float = WAIT):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        got = cond()
        if got:
            return got
        time.sleep(0.05)
    raise AssertionError(f"timed out waiting for {what}")


def _request(port, method, path, body=None, headers=None):
    c = http.client.HTTPConnection("127.0.0.1", port, timeout=30)
    c.request(method, path, body=body, headers=headers or {})
    r = c.getresponse()
    data = r.read()
    c.close()
    return r.status, data, r.getheader("Content-Type") or ""


def _get(port, path):
    status, data, _ = _request(port, "GET", path)
    return status, json.loads(data)


def _post(port, command: dict):
    status, data, _ = _request(port, "POST", "/api/control", json.dumps(command),
                               {"Content-Type": "application/json"})
    return status, json.loads(data)


def _machine(port) -> dict:
    return _get(port, "/api/state")[1]["machine"]


# --- the server, no browser -------------------------------------------------------------------
def test_refuses_a_non_loopback_address_unless_asked():
    for host in ("127.0.0.1", "::1", "localhost", "127.0.0.2"):
        check_host(host, allow_remote=False)
    for host in ("0.0.0.0", "192.0.2.7", "example.org"):
        with pytest.raises(UserError, match="--allow-remote"):
            check_host(host, allow_remote=False)
    check_host("0.0.0.0", allow_remote=True)


def test_command_line_refusal_is_one_line(capsys):
    assert cli.main(["panel", "--host", "0.0.0.0", "--port", "0"]) == 1
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "--allow-remote" in err, err
    assert "Traceback" not in err


def test_serves_the_page_and_its_assets_from_the_package(panel):
    port, _, _ = panel
    status, body, ctype = _request(port, "GET", "/")
    assert status == 200 and ctype.startswith("text/html")
    page = body.decode()
    for asset in ("/static/panel.js", "/static/panel.css"):
        assert asset in page
        status, _, _ = _request(port, "GET", asset)
        assert status == 200
    # nothing from elsewhere: no absolute URL loads an asset
    for name in ("index.html", "panel.js", "panel.css"):
        text = (ROOT / "sim" / "panel" / "static" / name).read_text()
        assert "http://" not in text.replace("http://www.w3.org/2000/svg", "")
        assert "https://" not in text and "//cdn" not in text


@pytest.mark.parametrize("method, path, body, headers, want", [
    ("GET", "/nope", None, {}, 404),
    ("GET", "/static/../server.py", None, {}, 404),
    ("GET", "/static/%2e%2e/server.py", None, {}, 404),
    ("PUT", "/api/control", "{}", {}, 405),
    ("DELETE", "/", None, {}, 405),
    ("POST", "/api/control", "{}", {"Content-Type": "text/plain"}, 415),
    ("POST", "/api/control", "{not json", {"Content-Type": "application/json"}, 400),
    ("POST", "/api/control", "[1, 2]", {"Content-Type": "application/json"}, 400),
    ("POST", "/api/control", '{"action": "fly away"}', {"Content-Type": "application/json"}, 400),
    ("POST", "/api/control", '{"action": "step", "by": "week"}',
     {"Content-Type": "application/json"}, 400),
    ("POST", "/api/control", '{"action": "step", "by": "sample", "n": true}',
     {"Content-Type": "application/json"}, 400),
    ("POST", "/api/control", '{"action": "speed", "speed": "warp"}',
     {"Content-Type": "application/json"}, 400),
    ("POST", "/api/control", '{"action": "upset", "word": "NOSUCH"}',
     {"Content-Type": "application/json"}, 400),
    ("POST", "/api/control", '{"action": "upset", "bit": 99}',
     {"Content-Type": "application/json"}, 400),
    ("POST", "/api/control", '{"action": "fly", "fc": 99}',
     {"Content-Type": "application/json"}, 400),
    ("POST", "/api/control", '{"action": "fly", "engine": "gates"}',
     {"Content-Type": "application/json"}, 400),
    ("POST", "/api/control", '{"action": "run", "extra": 1}',
     {"Content-Type": "application/json"}, 400),
    ("GET", "/", None, {"Host": "evil.example:8069"}, 403),
])
def test_bad_requests_are_4xx_and_one_line_in_the_log(panel, method, path, body, headers, want):
    port, runner, log = panel
    before = len(log)
    status, data, _ = _request(port, method, path, body, headers)
    assert status == want, data
    assert "error" in json.loads(data)
    new = log[before:]
    assert len(new) == 1 and "Traceback" not in new[0], new
    assert runner.is_alive()


def test_a_malformed_request_line_is_400(panel):
    port, runner, log = panel
    for raw in (b"GARBAGE\r\n\r\n", b"GET / HTTP/9.9\r\n\r\n", b"GET /" + b"x" * 70000 +
                b" HTTP/1.1\r\n\r\n"):
        with socket.create_connection(("127.0.0.1", port), timeout=10) as s:
            s.sendall(raw)
            head = s.recv(200).decode("latin-1")
        assert head.split()[1].startswith("4"), head
    assert runner.is_alive() and all("Traceback" not in line for line in log)


def test_the_event_stream_sends_states_to_two_pages(panel):
    port, runner, _ = panel
    streams = []
    for _ in range(2):
        c = http.client.HTTPConnection("127.0.0.1", port, timeout=30)
        c.request("GET", "/api/events")
        r = c.getresponse()
        assert r.status == 200 and r.getheader("Content-Type") == "text/event-stream"
        streams.append((c, r))
    seen = []
    for _, r in streams:
        states = []
        while len(states) < 3:
            line = r.fp.readline().decode()
            if line.startswith("data: "):
                states.append(json.loads(line[6:]))
        seen.append(states)
        assert [s["seq"] for s in states] == sorted({s["seq"] for s in states})
        assert states[-1]["flight"]["label"] == "FC-3 pullup"
        assert states[-1]["machine"]["layout"] == "registers"
    streams[0][0].close()                # a page closed: the other and the run go on
    _post(port, {"action": "step", "by": "sample"})
    r = streams[1][1]
    while True:
        line = r.fp.readline().decode()
        if line.startswith("data: ") and json.loads(line[6:])["seq"] > seen[1][-1]["seq"]:
            break
    streams[1][0].close()
    assert runner.is_alive()


def test_step_moves_the_machine_by_one_instruction(panel):
    port, _, _ = panel
    _post(port, {"action": "pause"})
    before = _machine(port)
    status, _ = _post(port, {"action": "step", "by": "instruction"})
    assert status == 200
    after = _machine(port)
    assert after["retired"] == before["retired"] + 1
    assert after["clock"] > before["clock"]


def test_an_upset_departs_and_recovers_against_the_twin(panel):
    port, _, _ = panel
    _post(port, {"action": "pause"})
    _post(port, {"action": "step", "by": "sample"})      # at a frame boundary
    status, answer = _post(port, {"action": "upset", "word": "DE", "bit": 13})
    assert status == 200 and answer["upset"].startswith("mem:scratchpad.storage:DE:")
    status, again = _post(port, {"action": "upset", "word": "VD", "bit": 1})
    assert status == 400 and "still being followed" in again["error"]
    _post(port, {"action": "step", "by": "sample", "n": 6})
    up = _get(port, "/api/state")[1]["upset"]
    assert up["state"] == "recovered", up
    assert up["max_dev_deg"] > 0.1 and up["frames_to_recover"] >= 1


def test_a_verilator_run_goes_on_and_loops():
    """The compiled RTL's session: the run keeps going through the flight's end (the machine
    from power-up again) without the page, and an upset's twin is a copy of the RTL's state."""
    runner, server = serve(Choice("wnc", "verilator", 3, "pullup", "none", 1.0), "127.0.0.1",
                           0, speed=None, running=True, log=lambda text: None)
    try:
        _until(lambda: runner.loops >= 2, "two loops of a 1 s flight", timeout=240)
        assert runner.message == "" and runner.is_alive()
        runner.submit({"action": "pause"})
        runner.submit({"action": "step", "by": "sample"})
        runner.submit({"action": "upset", "word": "DE", "bit": 13})
        runner.submit({"action": "step", "by": "sample", "n": 6})
        up = json.loads(runner.wait_change(-1, 0)[1])["upset"]
        assert up["state"] in ("recovered", "departed") and up["max_dev_deg"] > 0.1, up
    finally:
        runner.stop()
        server.close()
        runner.join(timeout=10)
    assert not runner.is_alive()


# --- in a browser ---------------------------------------------------------------------------
def _browser():
    """A headless Chromium through Selenium, or a skip saying in one line what is missing."""
    missing = [p for p in ("chromium", "chromedriver") if shutil.which(p) is None]
    try:
        from selenium import webdriver
        from selenium.webdriver.chrome.options import Options
        from selenium.webdriver.chrome.service import Service
    except ImportError:
        missing.append("selenium (pip)")
    if missing:
        pytest.skip(f"no browser: {', '.join(missing)} not installed "
                    "(apt-get install chromium chromium-driver; pip install selenium)")
    opts = Options()
    for a in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
              "--window-size=1400,1180", "--hide-scrollbars"):
        opts.add_argument(a)
    opts.binary_location = shutil.which("chromium")
    return webdriver.Chrome(service=Service(shutil.which("chromedriver")), options=opts)


@pytest.fixture(scope="module")
def page(panel):
    port = panel[0]
    driver = _browser()
    driver.get(f"http://127.0.0.1:{port}/")
    _until(lambda: driver.execute_script("return document.body.dataset.seq"), "the page")
    yield driver, port
    driver.quit()


def _text(driver, element_id: str) -> str:
    return driver.find_element("id", element_id).text


def _seq(driver) -> int:
    return int(driver.execute_script("return document.body.dataset.seq || 0"))


def _settle(driver, port):
    """Wait until the page shows the newest state the server has published."""
    want = _get(port, "/api/state")[1]["seq"]
    _until(lambda: _seq(driver) >= want, "the page to catch up")


def test_page_pause_and_step_move_the_pc_by_one_instruction(page):
    driver, port = page
    driver.find_element("id", "pause").click()
    _until(lambda: _text(driver, "run-state") == "paused", "the page to say paused")
    _settle(driver, port)
    before = _machine(port)
    assert _text(driver, "reg-pc").split()[0] == str(before["pc"])
    driver.find_element("id", "step-instruction").click()
    _until(lambda: _machine(port)["retired"] == before["retired"] + 1, "one instruction")
    _settle(driver, port)
    after = _machine(port)
    assert _text(driver, "reg-pc").split()[0] == str(after["pc"])
    assert int(_text(driver, "reg-clock")) == after["clock"] > before["clock"]
    cur = driver.find_element("css selector", "#listing .cur")
    assert int(cur.get_attribute("data-addr")) == after["pc_instr"]


def test_page_alpha_indicator_moves_with_alpha(page):
    driver, port = page
    _post(port, {"action": "speed", "speed": "max"})
    driver.find_element("id", "run").click()

    def needle():
        deg = float(driver.find_element("id", "aoa-needle").get_attribute("data-deg"))
        rot = driver.find_element("id", "aoa-needle").get_attribute("transform")
        return deg, float(rot[len("rotate("):-1])

    # the first reading once the page has drawn a world frame (until then the needle is at its
    # power-up place: a race the test used to lose on a loaded machine)
    _until(lambda: _get(port, "/api/state")[1].get("world") is not None
           and driver.find_element("id", "aoa-needle").get_attribute("data-deg") != "0",
           "the needle drawn from a world frame")
    first, _ = needle()
    _until(lambda: abs(needle()[0] - first) > 1.0, "alpha to change by a degree")
    driver.find_element("id", "pause").click()
    _until(lambda: _text(driver, "run-state") == "paused", "the page to say paused")
    _settle(driver, port)
    deg, angle = needle()
    world = _get(port, "/api/state")[1]["world"]
    assert deg == pytest.approx(world["alpha"], abs=1e-3)
    assert float(_text(driver, "alpha")) == pytest.approx(world["alpha"], abs=0.006)
    # the dial: -10 to 30 degrees over 270 degrees of arc
    assert angle == pytest.approx(-135 + (deg + 10) / 40 * 270, abs=1e-3)
    assert abs(deg - first) > 1.0


def test_page_upset_shows_and_recovers_and_screenshot(page):
    driver, port = page
    _post(port, {"action": "pause"})
    _post(port, {"action": "speed", "speed": 1})
    # the flight again from its start (level flight: the elevator word's flip is recomputed
    # away; in the pull-up it also moves the weight estimate, which keeps it)
    run_id = _get(port, "/api/state")[1]["run_id"]
    assert _post(port, {"action": "fly", "fc": 3, "maneuver": "pullup"})[0] == 200
    _until(lambda: _get(port, "/api/state")[1]["run_id"] == run_id + 1, "the flight again")
    _post(port, {"action": "pause"})
    _post(port, {"action": "step", "by": "sample", "n": 2})
    _until(lambda: driver.execute_script("return state.runId") == run_id + 1,
           "the page to load the new run's program")
    from selenium.webdriver.support.ui import Select
    Select(driver.find_element("id", "upset-word")).select_by_value("DE")
    Select(driver.find_element("id", "upset-bit")).select_by_value("13")
    made = _get(port, "/api/state")[1]["upsets_made"]
    driver.find_element("id", "upset").click()
    _until(lambda: _get(port, "/api/state")[1]["upsets_made"] == made + 1, "the upset")
    _settle(driver, port)
    status = driver.find_element("id", "upset-status")
    assert status.get_attribute("data-state") == "pending" and ":DE:" in status.text
    _post(port, {"action": "step", "by": "sample"})
    _settle(driver, port)
    assert status.get_attribute("data-state") == "departed"
    assert driver.find_element("id", "word-DE").get_attribute("class") in ("hit", "changed hit")
    _post(port, {"action": "step", "by": "sample", "n": 6})
    _settle(driver, port)
    assert status.get_attribute("data-state") == "recovered"
    assert "recovered after" in status.text and "DE" in status.text
    driver.find_element("id", "run").click()          # a live picture for the docs
    time.sleep(1.5)
    SHOT.parent.mkdir(parents=True, exist_ok=True)
    driver.save_screenshot(str(SHOT))
    assert SHOT.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and SHOT.stat().st_size > 20_000
    if os.environ.get("ALPHA69_SCREENSHOTS") == "docs":
        shutil.copyfile(SHOT, DOCS_SHOT)
