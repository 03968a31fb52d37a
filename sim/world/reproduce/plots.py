"""The report's figures redrawn from our models (``alpha69 reproduce --plots``, ``alpha69 fly
--plot``): Figures 11 / 15 (the aircraft's response) and 12-14 / 16-18 (alpha error per 5 %
sensor error, one panel per input)."""

from __future__ import annotations

from contextlib import nullcontext
from pathlib import Path

import numpy as np

from alpha69.files import OutputSet
from alpha69.plots import pyplot, save_figure
from alpha69.sim.world import maneuvers as mv
from alpha69.sim.world.channels import G, FlightRecord
from alpha69.sim.world.reproduce.data import COLUMN_LABEL, DEG as _DEG
from alpha69.sim.world.reproduce.studies import STUDY_INPUTS, sensor_error_study

__all__ = ["plot_response", "plot_study", "make_plots", "maneuvers", "study_maneuver"]


def plot_response(rec: FlightRecord, title: str, path: Path) -> Path:
    """Figures 11 / 15: aircraft response (alpha, beta; Ax, Ay, Az; theta, phi; V, Vdot, hdot)."""
    plt = pyplot()
    t = rec["t"]
    fig, axs = plt.subplots(4, 1, figsize=(8, 10), sharex=True)
    axs[0].plot(t, rec["alpha"] * _DEG, label="alpha")
    axs[0].plot(t, rec["beta"] * _DEG, label="beta")
    axs[0].set_ylabel("deg")
    for n in ("ax", "ay", "az"):
        axs[1].plot(t, rec[n] / G, label=f"{n.upper()[0]}{n[1]}_cg")
    axs[1].set_ylabel("g")
    axs[2].plot(t, rec["theta"] * _DEG, label="theta")
    axs[2].plot(t, rec["phi"] * _DEG, label="phi")
    axs[2].set_ylabel("deg")
    axs[3].plot(t, rec["vt"] - rec["vt"][0], label=f"V_a - {rec['vt'][0]:.0f} fps")
    axs[3].plot(t, rec["vt_dot"], label="V_a dot (fps/s)")
    axs[3].plot(t, rec["hdot"], label="hdot (fps)")
    axs[3].set_xlabel("time (s)")
    for a in axs:
        a.grid(True, alpha=0.3)
        a.legend(loc="upper right", fontsize=8)
    axs[0].set_title(title)
    fig.tight_layout()
    save_figure(fig, path, dpi=100)
    plt.close(fig)
    return path


def plot_study(study: dict, method: str, title: str, path: Path) -> Path:
    """Figures 12-14 / 16-18: alpha error per 5 % sensor error, one panel per input."""
    plt = pyplot()
    inputs = STUDY_INPUTS[method]
    fig, axs = plt.subplots(len(inputs), 1, figsize=(8, 1.7 * len(inputs) + 1), sharex=True)
    for a, name in zip(np.atleast_1d(axs), inputs):
        a.plot(study["t"], study["errors"][(method, name)], lw=1)
        a.set_ylabel(f"{COLUMN_LABEL.get(name, name)}\nerr (deg)", fontsize=8)
        a.grid(True, alpha=0.3)
    np.atleast_1d(axs)[0].set_title(title)
    np.atleast_1d(axs)[-1].set_xlabel("time (s)")
    fig.tight_layout()
    save_figure(fig, path, dpi=100)
    plt.close(fig)
    return path


def make_plots(directory, studies: dict | None = None, maneuver: str | None = None,
               aircraft=None, outputs=None) -> list[Path]:
    """Figures 11-18 as PNGs in ``directory``; with ``outputs`` (an OutputSet) they are staged
    and appear when the set commits."""
    d = Path(directory)
    own = outputs is None
    outputs = OutputSet() if own else outputs
    out = []
    place = lambda name: outputs.add(d / name, ".png", folder=d)
    with (outputs if own else nullcontext()):
        _make_plots(d, studies, maneuver, aircraft, place, out)
    return out


def _make_plots(d, studies, maneuver, aircraft, place, out) -> None:
    for fc, figs in ((1, (11, 12, 13, 14)), (3, (15, 16, 17, 18))):
        man = maneuver or study_maneuver(fc)
        st = (studies or {}).get(fc) or sensor_error_study(fc, man, aircraft=aircraft)
        man = st["record"].meta.get("maneuver", man)
        name = f"fig{figs[0]}_response_fc{fc}.png"
        plot_response(st["record"], f"Figure {figs[0]}: aircraft response, FC-{fc} ({man})",
                      place(name))
        out.append(d / name)
        for method, n in zip(("I", "II", "III"), figs[1:]):
            name = f"fig{n}_errors_fc{fc}_m{method}.png"
            plot_study(st, method, f"Figure {n}: sensor errors (5 %), FC-{fc}, Method {method}",
                       place(name))
            out.append(d / name)


def maneuvers() -> list[str]:
    return list(mv.MANEUVERS)


def study_maneuver(fc: int = 3) -> str:
    """IV.3.1: "Large bank angles and side-slip angles were produced using FC-1, whereas FC-3
    provided large normal and lateral accelerations"."""
    names = maneuvers()
    prefs = ("bank-sideslip", "pullup") if fc == 1 else ("pullup", "bank-sideslip")
    for pref in prefs:
        if pref in names:
            return pref
    return names[-1]
