"""``alpha69 panel``: the closed loop live in a web page on this computer (docs/panel.md): either
machine flying a flight of Table IV on an engine, its alpha against the truth, its front panel,
run, pause, step, speed and upsets. The page is served from the package at
http://127.0.0.1:PORT/; the simulation runs in this process until Ctrl-C."""

from __future__ import annotations

import argparse

from alpha69.cli import options

__all__ = ["register", "cmd_panel"]

DEFAULT_PORT = 8069


def _port(text: str) -> int:
    v = options.count(text) if text != "0" else 0
    if not 0 <= v <= 65535:
        raise argparse.ArgumentTypeError(f"a port is 0 to 65535, got '{text}'")
    return v


def _speed(text: str):
    if text in ("max", "real"):
        return None if text == "max" else 1.0
    v = options.finite(text)
    if not 0.01 <= v <= 1000:
        raise argparse.ArgumentTypeError(f"speed: 0.01 to 1000 (x real time) or max, "
                                                 f"got '{text}'")
    return v


def register(sub) -> None:
    p = sub.add_parser("panel", help="watch and steer a machine flying live, in a web page",
                       description="Serve a front panel of the closed loop at "
                                   "http://127.0.0.1:PORT/: the alpha indicator beside true "
                                   "alpha, attitude, Az, airspeed and the error against the "
                                   "report's target band; the WNC's registers, ROM listing and "
                                   "scratchpad or the DDA's units; run, pause, step, speed and "
                                   "an upset button. Everything is served from the package. "
                                   "Ctrl-C stops it.")
    p.add_argument("--port", type=_port, default=DEFAULT_PORT,
                   help=f"TCP port (default: {DEFAULT_PORT}; 0: any free port)")
    p.add_argument("--host", default="127.0.0.1",
                   help="address to serve on (default: 127.0.0.1; another than a loopback "
                        "address needs --allow-remote)")
    p.add_argument("--allow-remote", action="store_true",
                   help="serve a non-loopback --host (the panel has no login: anyone who "
                        "reaches the port can steer the run)")
    options.add_machine(p, what="the machine the page starts with")
    p.add_argument("--engine", choices=("verilator", "amaranth", "golden"), default="verilator",
                   help="engine the page starts with: verilator (fast), amaranth, golden "
                        "(default: verilator)")
    p.add_argument("--fc", type=options.flight_condition, default=3,
                   help="flight condition of Table IV (default: 3)")
    p.add_argument("--maneuver", choices=options.MANEUVER_NAMES, default="pullup",
                   metavar="NAME", help="manoeuvre, one of %(choices)s (default: pullup)")
    p.add_argument("--turbulence", choices=options.TURBULENCE_NAMES, default="none",
                   metavar="LEVEL", help="turbulence: %(choices)s (default: none)")
    p.add_argument("--seconds", type=options.seconds, default=12.0,
                   help="length of the flight, which repeats (default: 12)")
    p.add_argument("--speed", type=_speed, default=1.0,
                   help="x real time, or max (default: 1, real time)")
    p.add_argument("--paused", action="store_true", help="start paused")
    p.set_defaults(func=cmd_panel)


def cmd_panel(args) -> int:
    # deferred: the simulation is imported when a command runs, not when the parser is built
    from alpha69.sim.panel import serve
    from alpha69.sim.panel.flight import Choice
    choice = Choice(args.machine, args.engine, args.fc, args.maneuver, args.turbulence,
                    args.seconds)
    runner, server = serve(choice, args.host, args.port, args.allow_remote, speed=args.speed,
                           running=not args.paused)
    print(f"alpha69 panel: serving {server.url} (Ctrl-C stops)", flush=True)
    try:                 # Ctrl-C: the command line's one line and status 130, after this
        server.serve_forever(poll_interval=0.25)
    finally:
        runner.stop()
        server.close()
        runner.join(timeout=5)
    return 0
