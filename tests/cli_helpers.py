"""What the command-line tests share: a command's one-line error, the example program, a short
sensor trace."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from alpha69 import cli
from alpha69.sim.world import trace
from alpha69.sim.world.channels import FlightRecord

ROOT = Path(__file__).parents[1]
POLY = ROOT / "firmware" / "wnc" / "examples" / "poly.s"


def one_line_error(capsys, argv, *, rc=1):
    got = cli.main([str(a) for a in argv])
    err = capsys.readouterr().err
    assert got == rc, err
    assert len(err.strip().splitlines()) == 1, err
    assert "Traceback" not in err and "np.float64" not in err
    return err


def trace_with(tmp_path, t_scale=1.0, rate="50.0"):
    """A five-sample trace (level flight) written with its time axis scaled by ``t_scale`` and
    the rate its header states."""
    n = 5
    t = np.arange(n) * 0.02 * t_scale
    one = np.ones(n)
    rec = FlightRecord({"t": t, "ax": 0 * one, "ay": 0 * one, "az": -32.0 * one,
                        "theta": 0.05 * one, "phi": 0 * one, "vt": 800 * one, "hdot": 0 * one,
                        "mach": 0.8 * one, "rho": 0.002 * one, "qbar": 640 * one, "de": 0 * one,
                        "df": 0 * one, "throttle": 0.5 * one}, {"sensors": {"sample_rate_hz":
                                                                          float(rate)}})
    return trace.write_trace(rec, tmp_path / "t.csv")
