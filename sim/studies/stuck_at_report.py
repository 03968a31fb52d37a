"""The stuck-at campaigns written up (``alpha69 fault-report``, docs/faults.md "Stuck-at faults"):
the classes of ``sim.studies.stuck_at`` per unit of each machine's block diagram (Figure 29,
Figure 28), the fault counts before and after collapsing, when alpha first went wrong (its
percentiles and a PNG of its CDF per machine), the worst silent fault of each unit, the speed,
and the command and flight that produced each table."""

from __future__ import annotations

from collections import Counter, defaultdict

import numpy as np

from alpha69.plots import pyplot, save_figure
from alpha69.sim.engines.lanes import sites as lane_sites
from alpha69.sim.machines import machine as descriptor
from alpha69.sim.studies import lane_flights as lf, stuck_at
from alpha69.sim.studies.stuck_at import ALPHA_TOLERANCE_DEG, CLASSES
from alpha69.sim.studies.upset_report import percentiles

__all__ = ["summary", "command", "markdown", "plot", "RULES", "intro"]

# the lane engine's collapsing rules (sim/engines/lanes/sites.py collapse), in the report's words
RULES = ("a pin on a net with one reader is that net's driver's output (same value); an "
         "inverter's input stuck at v is its output stuck at not-v; an AND input stuck at 0 is "
         "its output stuck at 0, a NAND input stuck at 0 its output stuck at 1, a NOR input "
         "stuck at 1 its output stuck at 0; an AND-OR-INVERT's A and B stuck at 0 are one "
         "fault, C and D likewise; a flip-flop's clock pin stuck at 0 or at 1 is one fault (it "
         "never clocks again). Not merged: a flip-flop's D pin with its Q (they differ until the "
         "first clock), exclusive-OR and multiplexer pins, and an output that is also a port or "
         "memory input with its readers' pins")


def command(meta: dict) -> str:
    return (f"alpha69 faults --machine {meta['machine']} --fc {meta['fc']} --maneuver "
            f"{meta['maneuver']} --seconds {meta['seconds']:g}")


def summary(meta: dict, reps: dict, passes: list) -> dict:
    """One stuck-at campaign's figures: ``reps``, the representatives' results of its file."""
    m = meta["machine"]
    got = stuck_at.expand(m, reps)
    by_unit: dict = defaultdict(Counter)
    first: dict = defaultdict(list)
    worst: dict = {}
    d = lf.design(m)
    for key, r in got.items():
        f = stuck_at.parse_key(key)
        unit = stuck_at.unit_of(m, f)
        by_unit[unit][r["class"]] += 1
        if r["first_wrong_s"] is not None:
            first[unit].append(r["first_wrong_s"])
        if r["class"] == "alpha wrong":
            e = r["alpha_error_deg"] if r["alpha_error_deg"] is not None else 1e9
            if unit not in worst or e > worst[unit][0]:
                worst[unit] = (e, lane_sites.describe(d, f))
    w = lf.window(meta)
    speed = [p["lane_clocks_per_second"] for p in passes if p.get("lane_clocks_per_second")]
    return {"machine": m, "meta": meta, "faults": len(got), "classes_run": len(reps),
            "total": Counter(r["class"] for r in got.values()), "by_unit": by_unit,
            "first": first, "worst": worst, "window": w,
            "all_first": sorted(x for v in first.values() for x in v),
            "lane_clocks_per_second": float(np.median(speed)) if speed else 0.0,
            "wall_s": float(sum(p.get("wall_s") or 0 for p in passes)),
            "passes": len(passes)}


def intro() -> list[str]:
    return ["## Stuck-at faults", "",
            "Every fault site of the TTL netlist (`alpha69 gates`), stuck at 0 and at 1: each "
            "cell's output and each of its input pins (a pin on a net that fans out is a fault "
            "of that branch alone). Equivalent faults are collapsed first; one lane runs each "
            "class's representative, and its result is every member's (counts below are of "
            f"faults, every member counted in its own unit). Collapsing rules: {RULES}. Each "
            "faulty lane is compared with the fault-free lane 0 of its pass at every step "
            "(WNC: each frame's alpha word; DDA: the D/A word at every 192 us cycle end): "
            "**overrun** (some frame did not reach the idle loop before the next interrupt: "
            "the 20 ms deadline missed, or a hang; the DDA has no deadline), **stuck** (the "
            "alpha word frozen, at zero or a full scale, or where the fault-free one moved), "
            f"**alpha wrong** (more than {ALPHA_TOLERANCE_DEG} deg off at some step, and "
            "nothing tells: silent), **no effect** (within "
            f"{ALPHA_TOLERANCE_DEG} deg at every step). *First off*: the time at which alpha "
            f"first left the fault-free value by more than {ALPHA_TOLERANCE_DEG} deg. The "
            "memories (the MOS parts) have no stuck-at sites.", ""]


def _s(v) -> str:
    return "-" if v is None else f"{v:.3f}"


def markdown(s: dict) -> str:
    """One machine's stuck-at section."""
    m = descriptor(s["machine"])
    meta, rtl, w = s["meta"], m.rtl, s["window"]
    (a0, a1), (z0, z1) = w["alpha_deg"], w["az_g"]
    n_all, n_cls = meta["faults"], meta["classes"]
    L = [f"### {m.title[0].upper() + m.title[1:]}", "",
         f"`{command(meta)}`: {m.program_name} flew FC-{meta['fc']} {meta['maneuver']} for "
         f"{w['seconds']:g} s ({w['frames']} frames of 20 ms): true alpha {a0:.2f} to "
         f"{a1:.2f} deg (furthest from trim at {w['peak_s']:.2f} s), Az {z0:.2f} to "
         f"{z1:.2f} g. {n_all} faults ({len(lf.design(s['machine']).cells)} cell outputs and "
         f"{len(lane_sites.pin_sites(lf.design(s['machine'])))} input pins, each stuck at 0 "
         f"and at 1) collapse into {n_cls} classes; {s['classes_run']} classes run, covering "
         f"{s['faults']} faults.", "",
         "| Unit | Faults | " + " | ".join(CLASSES) + " | first off, median (s) |",
         "|---|---:|" + "---:|" * len(CLASSES) + "---:|"]
    order = list(rtl.units)
    key = lambda u: order.index(u) if u in order else 99
    for unit in sorted(s["by_unit"], key=key):
        c = s["by_unit"][unit]
        q = percentiles(s["first"].get(unit, []))
        L.append(f"| {rtl.label(unit)} | {sum(c.values())} | "
                 + " | ".join(str(c[k]) for k in CLASSES) + f" | {_s(q and q[50])} |")
    t = s["total"]
    q = percentiles(s["all_first"])
    L.append(f"| **All** | **{s['faults']}** | " + " | ".join(f"**{t[k]}**" for k in CLASSES)
             + f" | **{_s(q and q[50])}** |")
    if q:
        L += ["", f"Alpha first off (the {len(s['all_first'])} faults that put it off): median "
              f"{q[50]:.3f} s, 90 % by {q[90]:.3f} s, 99 % by {q[99]:.3f} s into the flight."]
    L += ["", "Worst silent fault of each unit (alpha wrong, largest error):", "",
          "| Unit | Fault | Worst alpha error (deg) |", "|---|---|---:|"]
    for unit in sorted(s["worst"], key=key):
        e, what = s["worst"][unit]
        L.append(f"| {rtl.label(unit)} | {what} | {'no output' if e >= 1e9 else f'{e:.2f}'} |")
    L += ["", f"{t['no effect']} faults had no effect on alpha over the flight (logic not "
          f"exercised, {m.quiet_faults_note}, or masked)."]
    if s["lane_clocks_per_second"]:
        L += ["", f"Speed: {s['passes']} passes, {s['wall_s'] / 60:.1f} CPU-minutes in all "
              f"(with the batch libraries' compiles), median "
              f"{s['lane_clocks_per_second'] / 1e6:.0f} M lane-clocks per second."]
    return "\n".join(L) + "\n"


def plot(summaries: list[dict], path) -> None:
    """The CDF of the time alpha first went wrong, per machine, as a fraction of all faults."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(8, 4))
    for s in summaries:
        t = np.asarray(s["all_first"], float)
        if len(t):
            ax.step(np.sort(t), np.arange(1, len(t) + 1) / s["faults"], where="post",
                    label=f"{descriptor(s['machine']).short} ({len(t)} of {s['faults']})")
        ax.axvline(s["window"]["peak_s"], color="0.6", lw=0.8, ls="--")
    ax.set_xlabel("time into the flight (s); dashed: alpha furthest from trim")
    ax.set_ylabel("fraction of all stuck-at faults")
    ax.set_title(f"Alpha first more than {ALPHA_TOLERANCE_DEG} deg off the fault-free alpha")
    ax.grid(True, alpha=0.3)
    ax.legend()
    fig.tight_layout()
    save_figure(fig, path)
    plt.close(fig)
