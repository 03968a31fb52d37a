"""``alpha69 panel``: a front panel in the browser for either machine flying the closed loop live
(report Sections IV-V): the aircraft's instruments and alpha against the truth, the machine's
registers, program and memory (the WNC of V.4) or its board of units (the DDA of V.3), run,
pause and step, speed, and an upset button that shows the recovery (V.4.1).

``flight`` the flight and its instruments; ``cores`` a stepping session (``sim.session``) fed
and read as the closed loop does; ``feed``, ``wnc_feed``, ``dda_feed`` a machine flying the
flight beside its fault-free twin; ``runner`` the run's thread (pacing, commands, snapshots);
``protocol`` the page's commands; ``server`` the HTTP server (server-sent events);
``static/`` the page. docs/panel.md shows it.
"""

from __future__ import annotations

__all__ = ["FeedMaker", "serve"]


class FeedMaker:
    """``maker(choice, flight)``: a Feed of the chosen machine and engine, its alpha program
    built once per machine (the feeds are chosen by the step the machine computes in: frames
    on the WNC's registers view, cycles on the DDA's board)."""

    def __init__(self, machines):
        # deferred: the machines' descriptors import their firmware and engines
        from alpha69.sim.machines import machine
        from alpha69.sim.panel.dda_feed import DDAFeed
        from alpha69.sim.panel.wnc_feed import WNCFeed
        from alpha69.sim.session import engines_of
        kinds = {"frame": WNCFeed, "cycle": DDAFeed}
        self.descriptors = {name: machine(name) for name in machines}
        self.kinds = {name: kinds[d.step] for name, d in self.descriptors.items()}
        self.titles = {name: d.title for name, d in self.descriptors.items()}
        self.engines = {name: engines_of(name) for name in machines}
        self._programs = {}

    def __call__(self, choice, flight):
        d = self.descriptors[choice.machine]
        if choice.machine not in self._programs:
            self._programs[choice.machine] = d.program()
        return self.kinds[choice.machine](d, choice.engine, self._programs[choice.machine],
                                          flight)


def serve(choice, host: str, port: int, allow_remote: bool = False, speed=1.0,
          running: bool = True, log=None):
    """A started run of ``choice`` and its server (not yet serving: call
    ``server.serve_forever()``); the caller closes both."""
    # deferred: the run imports the world and the machines
    from alpha69.sim.machines import NAMES
    from alpha69.sim.panel.runner import Runner
    from alpha69.sim.panel.server import PanelServer, check_host
    check_host(host, allow_remote)           # before anything is built
    maker = FeedMaker(NAMES)
    runner = Runner(choice, maker, maker.engines, speed=speed, running=running, log=log)
    server = PanelServer(runner, host, port, allow_remote, log=log)
    runner.log = server.note
    runner.start()
    return runner, server
