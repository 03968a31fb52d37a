"""The live run behind the panel (report Sections IV-V: the computer in the closed loop, in real
time): one thread that flies the chosen flight on the chosen machine and engine, paced to real
time (or a multiple of it, or as fast as it goes), takes the page's commands between steps, and
publishes what the page shows about twenty times a second. The pages are views of it: any number
may watch, and closing one stops nothing.

The run says when it falls behind: the rate it achieves (simulated seconds per second, over the
last second) below 95% of the rate asked for, or a backlog of more than a quarter of a second
that it had to drop.
"""

from __future__ import annotations

import collections
import json
import math
import queue
import threading
import time

from alpha69.errors import UserError
from alpha69.sim.loop.flights import SAMPLE_S
from alpha69.sim.loop.metrics import finite
from alpha69.sim.panel.flight import Choice, fly_choice, reading

__all__ = ["Runner", "PUBLISH_HZ", "STRIP_SAMPLES"]

PUBLISH_HZ = 20              # page updates a second (the brief asks for at least 10)
STRIP_SAMPLES = 250          # the waveform strip: the last 5 s of samples
BACKLOG_S = 0.25             # simulated time the run may owe before it drops it and says so
RATE_WINDOW_S = 1.0


class Runner(threading.Thread):
    """See the module docstring. ``open_feed(choice, flight)`` makes a ``sim.panel.feed.Feed``
    (the machine and engine of ``choice``); ``machines``: machine name -> its engines (what
    the page may choose)."""

    def __init__(self, choice: Choice, open_feed, machines: dict[str, list[str]],
                 speed: float | None = 1.0, running: bool = True, log=None):
        super().__init__(name="alpha69-panel-run", daemon=True)
        self.open_feed, self.machines = open_feed, machines
        self.choice = choice.checked(machines)
        self.log = log or (lambda text: None)
        self.speed, self.running = speed, running
        self.commands: queue.Queue = queue.Queue()
        self.changed = threading.Condition()
        self.seq, self.message_json = 0, "{}"
        self.program_json = "{}"
        self.run_id = 0
        self._halt = threading.Event()
        self.feed = self.flight = None
        self._preparing: threading.Thread | None = None
        self._ready = None
        self.message = ""
        self._reset_clock()
        self.strip = collections.deque(maxlen=STRIP_SAMPLES)
        self.last = None                     # (k, alpha, twin's alpha) of the last sample
        self.loops = 0
        self.samples_total = 0
        self._rate = collections.deque()
        self._dropped_at = -1e9

    # --- the page's side ---------------------------------------------------------------------
    def submit(self, command: dict, timeout: float = 20.0) -> dict:
        """Apply ``command`` in the run's thread; its answer, or a UserError."""
        done, box = threading.Event(), {}
        self.commands.put((command, done, box))
        if not done.wait(timeout):
            raise UserError("the run did not answer in time (a long step?); try again")
        if "error" in box:
            raise UserError(box["error"])
        return box.get("answer", {"ok": True})

    def wait_change(self, seq: int, timeout: float) -> tuple[int, str]:
        """The newest snapshot once its number differs from ``seq`` (or at ``timeout``)."""
        with self.changed:
            if self.seq == seq:
                self.changed.wait(timeout)
            return self.seq, self.message_json

    def stop(self) -> None:
        self._halt.set()
        self.commands.put((None, None, None))

    # --- the run's thread --------------------------------------------------------------------
    def run(self) -> None:
        self._prepare(self.choice)
        self._next_publish = 0.0
        while not self._halt.is_set():
            self._swap()
            self._commands(block=not self.running or self.feed is None)
            if self.feed is not None and self.running:
                self._advance(self._next_publish)
            self._tick()
        if self.feed is not None:
            self.feed.close()

    def _tick(self) -> None:
        """Publish when it is time (also called inside a long sample: ``cores.Core.tick``)."""
        now = time.monotonic()
        if now >= self._next_publish:
            self._publish()
            # paused, nothing changes but by a command (which publishes at once)
            self._next_publish = now + (1.0 / PUBLISH_HZ if self.running else 1.0)

    def _reset_clock(self) -> None:
        self._t_ref, self._k_ref = time.monotonic(), getattr(self, "samples_total", 0)

    def _prepare(self, choice: Choice) -> None:
        """Fly ``choice`` in a worker (a second or two; the run goes on meanwhile); its machine
        is loaded in this thread when the flight is ready (:meth:`_swap`)."""
        self.message = f"preparing {choice.label} on {choice.machine} ({choice.engine}) ..."

        def work():              # the world only: a Verilator model runs in the thread that
            try:                 # made it (docs/interpretations.md P6), the run's own
                self._ready = (choice, fly_choice(choice), None)
            except UserError as exc:
                self._ready = (choice, None, str(exc))
            except (OSError, RuntimeError, ValueError) as exc:
                self._ready = (choice, None, f"{choice.label}: {exc}")
        self._preparing = threading.Thread(target=work, name="alpha69-panel-prepare",
                                           daemon=True)
        self._preparing.start()

    def _swap(self) -> None:
        if self._ready is None:
            return
        choice, flight, error = self._ready
        self._ready, self._preparing = None, None
        if flight is not None:
            try:
                feed = self.open_feed(choice, flight)
            except UserError as exc:
                flight, error = None, str(exc)
            except (OSError, RuntimeError, ValueError) as exc:
                flight, error = None, f"{choice.label}: {exc}"
        if flight is None:
            self.message = f"could not fly: {error}"
            self.log(self.message)
            return
        if self.feed is not None:
            self.feed.close()
        self.choice, self.flight, self.feed = choice, flight, feed
        feed.core.tick = self._tick
        self.run_id += 1
        self.program_json = json.dumps({"run_id": self.run_id, **feed.program_view()})
        self.strip.clear()
        self.last, self.loops, self.message = None, 0, ""
        self._reset_clock()
        self._rate.clear()

    def _commands(self, block: bool) -> None:
        try:
            item = self.commands.get(timeout=1.0 / PUBLISH_HZ) if block else \
                self.commands.get_nowait()
        except queue.Empty:
            return
        while item is not None:
            command, done, box = item
            if command is not None:
                try:
                    box["answer"] = self._apply(command)
                except UserError as exc:
                    box["error"] = str(exc)
                self._publish()
            if done is not None:
                done.set()
            try:
                item = self.commands.get_nowait()
            except queue.Empty:
                item = None

    def _apply(self, c: dict) -> dict:
        action = c["action"]
        if action == "fly":
            if self._preparing is not None:
                raise UserError("a flight is being prepared; wait for it")
            choice = Choice(**{k: c.get(k, getattr(self.choice, k)) for k in
                               ("machine", "engine", "fc", "maneuver", "turbulence",
                                "seconds")}).checked(self.machines)
            self._prepare(choice)
            return {"ok": True, "preparing": choice.label}
        if action == "speed":
            self.speed = c["speed"]
            self._reset_clock()
            self._rate.clear()
            return {"ok": True}
        if action == "pause":
            self.running = False
            return {"ok": True}
        if action == "run":
            self.running = True
            self._reset_clock()
            self._rate.clear()
            return {"ok": True}
        if self.feed is None:
            raise UserError("no machine is loaded yet")
        if action == "step":
            self.running = False
            for _ in range(c.get("n", 1)):
                self._restart_if_done()
                self.feed.do_step(c["by"])
                self._collect()
            return {"ok": True, "clock": self.feed.core.clock}
        if action == "upset":
            text = self.feed.upset(c.get("word"), c.get("bit"))
            self.log(f"upset {text}")
            return {"ok": True, "upset": text}
        raise UserError(f"unknown action {action!r}")

    def _restart_if_done(self) -> None:
        """After the flight's last sample: the flight again from its start, the machine from
        power-up (docs/interpretations.md P2)."""
        if self.feed.done:
            self.feed.close()
            self.feed = self.open_feed(self.choice, self.flight)
            self.feed.core.tick = self._tick
            self.loops += 1

    def _collect(self) -> None:
        for k, alpha, twin in self.feed.take_readouts():
            r = reading(self.flight, k, alpha)
            rec = self.feed.recovery
            dev = None
            if twin is not None and rec is not None and k >= rec.sample and (
                    not rec.finished or k <= (rec.recovered_at or k)):
                dev = alpha - twin
            t = self.loops * self.flight.seconds + r["t"]
            self.strip.append((t, r["alpha"], r["alpha_true"], r["error"], r["band"],
                               None if dev is None else math.degrees(dev)))
            self.last = (k, alpha, twin)
            self.samples_total += 1

    def _advance(self, next_publish: float) -> None:
        """Run the samples due by now (all that fit before the next publication)."""
        now = time.monotonic()
        budget_end = max(next_publish, now + 0.005)
        if self.speed is None:
            while time.monotonic() < budget_end:
                self._one_sample()
        else:
            due = self._k_ref + (now - self._t_ref) * self.speed / SAMPLE_S
            limit = BACKLOG_S * max(1.0, self.speed) / SAMPLE_S
            if due - self.samples_total > limit:
                # too far behind: owe no more than the limit (the rest is dropped, and said)
                self._dropped_at = now
                self._t_ref, self._k_ref = now, self.samples_total + limit
                due = self._k_ref
            while self.samples_total < int(due) and time.monotonic() < budget_end:
                self._one_sample()
            if self.samples_total >= int(due):
                wait = (int(due) + 1 - self._k_ref) * SAMPLE_S / self.speed + self._t_ref
                self._commands_until(min(wait, next_publish))
        self._rate.append((time.monotonic(), self.samples_total))
        while self._rate and self._rate[0][0] < time.monotonic() - RATE_WINDOW_S:
            self._rate.popleft()

    def _commands_until(self, deadline: float) -> None:
        left = deadline - time.monotonic()
        if left > 0:
            try:
                item = self.commands.get(timeout=left)
            except queue.Empty:
                return
            self.commands.put(item)            # handled at the top of the loop, in order

    def _one_sample(self) -> None:
        self._restart_if_done()
        self.feed.run_sample()
        self._collect()

    # --- what the page is sent ---------------------------------------------------------------
    def _rates(self) -> tuple[float | None, float | None]:
        if len(self._rate) < 2:
            return None, None
        (t0, k0), (t1, k1) = self._rate[0], self._rate[-1]
        if t1 - t0 < 0.3:
            return None, None
        per_s = (k1 - k0) / (t1 - t0)
        return per_s * SAMPLE_S, per_s

    def _publish(self) -> None:
        rate, per_s = self._rates() if self.running else (None, None)
        behind = bool(self.running and self.speed is not None and (
            (rate is not None and rate < 0.95 * self.speed)
            or time.monotonic() - self._dropped_at < RATE_WINDOW_S))
        status = {"running": self.running, "speed": self.speed, "rate": rate,
                  "samples_per_s": per_s, "behind": behind, "message": self.message,
                  "behind_text": (f"falling behind real time: x{rate:.2f} of x{self.speed:g}"
                                  if behind and rate is not None else
                                  "falling behind real time")}
        snap = {"seq": self.seq + 1, "run_id": self.run_id, "status": status,
                "flight": None, "world": None, "machine": None, "strip": None, "upset": None}
        if self.feed is not None:
            c, f = self.choice, self.feed
            k = self.last[0] if self.last else 0
            snap["flight"] = {"label": c.label, "machine": c.machine, "engine": c.engine,
                              "machine_title": f.machine.title, "fc": c.fc,
                              "maneuver": c.maneuver, "turbulence": c.turbulence,
                              "t": self.flight.time(k), "frame": k, "frames": f.n,
                              "loops": self.loops, "clock": f.core.clock}
            if self.last is not None:
                snap["world"] = reading(self.flight, k, self.last[1])
            snap["machine"] = f.panel()
            cols = list(zip(*self.strip)) if self.strip else [[]] * 6
            snap["strip"] = dict(zip(("t", "alpha", "alpha_true", "error", "band", "dev"),
                                     (list(col) for col in cols)))
            snap["upset"] = f.recovery.view() if f.recovery is not None else None
            snap["upsets_made"] = f.upsets_made
        text = json.dumps(finite(snap), separators=(",", ":"))
        with self.changed:
            self.seq += 1
            self.message_json = text
            self.changed.notify_all()

