"""The files of a run of flights, the same for every machine: ``frames.csv`` (one row per 20 ms
sample) and the plot ``alpha.png`` (one column per flight; the rows a machine asks for)."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from alpha69.plots import pyplot, save_figure
from alpha69.sim.loop.metrics import alpha_rate_dps, target_of

__all__ = ["write_csv", "plot", "CSV_COLUMNS", "PLOT_ROWS"]

CSV_COLUMNS = ["segment", "frame", "t_s", "alpha_true_deg", "alpha_deg", "alpha_float_deg",
               "alpha_i_deg", "weight_lb", "az_g", "busy_clocks"]
G = 32.174


def write_csv(runs, path: Path) -> None:
    with open(path, "w", newline="") as f:           # a staged file of the run's OutputSet
        w = csv.writer(f)
        w.writerow(CSV_COLUMNS)
        for run in runs:
            r, o = run.record, run.outputs
            busy = run.busy or [None] * len(r)
            for k in range(len(r)):
                w.writerow([run.label, k, f"{r['t'][k]:.3f}",
                            f"{np.degrees(r['alpha'][k]):.4f}" if "alpha" in r else "",
                            f"{np.degrees(o['ALPHA'][k]):.4f}",
                            f"{np.degrees(run.float_outputs['ALPHA'][k]):.4f}",
                            f"{np.degrees(o['ALPHAI'][k]):.4f}",
                            f"{o['WT'][k]:.1f}", f"{r['az'][k] / G:.4f}",
                            busy[k] if busy[k] is not None else ""])


def _alpha(ax, run, who, twin):
    r, o, t = run.record, run.outputs, run.record["t"]
    if "alpha" in r:                # a trace may have no true alpha
        ax.plot(t, np.degrees(r["alpha"]), "k", lw=1.2, label="true")
    ax.plot(t, np.degrees(o["ALPHA"]), "C0", lw=0.9, label=f"{who} (Method III)")
    if not np.all(np.isnan(o["ALPHAI"])):
        ax.plot(t, np.degrees(o["ALPHAI"]), "C1", lw=0.7, label=f"{who} alpha_i (Method II)")
    ax.set_title(run.label, fontsize=9)


def _error(ax, run, who, twin):
    r, o, t = run.record, run.outputs, run.record["t"]
    if "alpha" in r:
        ax.plot(t, np.degrees(o["ALPHA"] - r["alpha"]), "C0", lw=0.8, label=f"{who} - true")
    ax.plot(t, np.degrees(o["ALPHA"] - run.float_outputs["ALPHA"]), "C3", lw=0.8,
            label=f"{who} - {twin}")
    target = target_of(run)                    # this flight's, IV.4
    ax.axhline(target, color="grey", ls=":", lw=0.7, label=f"target +-{target} deg (IV.4)")
    ax.axhline(-target, color="grey", ls=":", lw=0.7)


def _az(ax, run, who, twin):
    ax.plot(run.record["t"], run.record["az"] / G, "C2", lw=0.8)


def _weight(ax, run, who, twin):
    t = run.record["t"]
    ax.plot(t, run.outputs["WT"], "C4", lw=0.8, label="estimate")
    if "mass" in run.record:
        ax.plot(t, run.record["mass"] * G, "k:", lw=0.8, label="true")


def _alpha_rate(ax, run, who, twin, slew_dps=None):
    ax.plot(run.record["t"], alpha_rate_dps(run), "C2", lw=0.8)
    if slew_dps:
        ax.axhline(slew_dps, color="C3", ls="--", lw=0.7)


# row name -> (drawing, y label, legend font size in the first column (0: none))
PLOT_ROWS = {"alpha": (_alpha, "alpha (deg)", 7), "error": (_error, "alpha error (deg)", 6),
             "az": (_az, "Az (g)", 0), "weight": (_weight, "weight (lb)", 7),
             "alpha_rate": (_alpha_rate, "|true alpha rate| (deg/s)", 0)}


def plot(runs, path, rows=("alpha", "error", "az", "weight"), who: str = "machine",
         twin: str = "float twin", slew_dps: float | None = None) -> None:
    """The flights side by side, ``rows`` (names of ``PLOT_ROWS``) one under the other; ``who``
    names the machine in the legends, ``twin`` its double-precision model; ``slew_dps``: the
    machine's slew capability on the alpha-rate row."""
    plt = pyplot()
    n = len(runs)
    fig, axes = plt.subplots(len(rows), n, figsize=(3.2 * n + 1, 2.25 * len(rows)),
                             squeeze=False, sharex="col")
    for j, run in enumerate(runs):
        for i, row in enumerate(rows):
            draw = PLOT_ROWS[row][0]
            if row == "alpha_rate":
                draw(axes[i][j], run, who, twin, slew_dps)
            else:
                draw(axes[i][j], run, who, twin)
        axes[-1][j].set_xlabel("t (s)")
    for i, row in enumerate(rows):
        _, label, font = PLOT_ROWS[row]
        axes[i][0].set_ylabel(label)
        if font and row != "error":
            axes[i][0].legend(fontsize=font)
        if row == "error":                 # each flight's own target (+-0.5 deg at FC-10)
            for ax in axes[i]:
                ax.legend(fontsize=font)
    fig.tight_layout()
    save_figure(fig, path, dpi=90)
    plt.close(fig)
