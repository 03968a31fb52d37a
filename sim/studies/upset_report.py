"""The upset campaigns written up (``alpha69 fault-report``, docs/faults.md "Upsets"; the campaign
section of docs/dda-vs-wnc.md): per class the fraction of upsets with its 95 % Wilson interval,
the distribution of the time until recovered (median, 90th and 99th percentiles, a PNG of its
histogram and CDF per machine and correction), the classes per part of the state, and the two
claims of report Section V.4.1 judged on those intervals.
"""

from __future__ import annotations

import math
from collections import Counter, defaultdict

import numpy as np

from alpha69.plots import pyplot, save_figure
from alpha69.sim.studies.lane_flights import THRESHOLD_DEG, flight_label
from alpha69.sim.studies.upset_campaign import CLASSES, RECOVERED_MARGIN_S

__all__ = ["wilson", "percentiles", "summary", "label", "command", "verdict", "markdown",
           "plot", "claims", "CONFIRM", "REFUTE", "Z95"]

Z95 = 1.959964            # the normal quantile of a two-sided 95 % interval
CONFIRM, REFUTE = 0.9, 0.5  # a claim's share: confirmed if the interval is above 90 %, refuted
                            # if it is below 50 % (most cases go against it), else partly


def wilson(k: int, n: int, z: float = Z95) -> tuple[float, float]:
    """The Wilson score interval of a fraction ``k / n`` (95 % by default); (0, 1) for n = 0."""
    if n <= 0:
        return 0.0, 1.0
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z / (1 + z * z / n) * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return max(0.0, centre - half), min(1.0, centre + half)


def percentiles(values, qs=(50, 90, 99)) -> dict | None:
    """{q: the q-th percentile} of ``values`` (linear interpolation); None if there are none."""
    v = np.asarray([x for x in values if x is not None], dtype=float)
    if not len(v):
        return None
    return {q: float(np.percentile(v, q)) for q in qs}


def _share(k: int, n: int) -> dict:
    lo, hi = wilson(k, n)
    return {"k": k, "n": n, "fraction": k / n if n else 0.0, "ci": [lo, hi]}


def part_of(text: str) -> str:
    """The part of the state an upset's text names (``upset_campaign.state_parts``): the
    flip-flops (``ff:``), or its memory or shift register (``mem:``)."""
    kind, name = text.split(":")[:2]
    return "flip-flops" if kind == "ff" else name


def summary(meta: dict, results: dict) -> dict:
    """The figures of one upset campaign (JSON-able: the comparison page caches them)."""
    rs = list(results.values())
    n = len(rs)
    count = Counter(r["class"] for r in rs)
    effect = [r for r in rs if r["class"] != "no effect"]
    departed = [r for r in rs if r["class"] in ("recovered", "not recovered")]
    recovered = [r for r in rs if r["class"] == "recovered"]
    by_part: dict = defaultdict(Counter)
    for r in rs:
        by_part[part_of(r["text"])][r["class"]] += 1
    return {"label": label(meta), "command": command(meta), "flight": flight_label(
                {**meta, "seconds": meta["seconds"] + meta["observe"]}),
            "machine": meta["machine"], "options": meta.get("options", {}), "upsets": n,
            "flight_spec": {"fc": meta["fc"], "maneuver": meta["maneuver"],
                            "seconds": meta["seconds"] + meta["observe"]},
            "classes": {c: _share(count[c], n) for c in CLASSES},
            "recovery_s": percentiles(r["recovered_s"] for r in recovered),
            "recovered_times": sorted(r["recovered_s"] for r in recovered),
            "remains": _share(sum(not r["state_restored"] for r in effect), len(effect)),
            "removed": _share(sum(r["state_restored"] for r in effect), len(effect)),
            "next_step": _share(sum(r["class"] == "recovered" and r["recovered_steps"] <= 1
                                    for r in departed), len(departed)),
            "alpha_recovered": _share(len(recovered), len(departed)),
            "restored_after_recovery": _share(sum(r["state_restored"] for r in recovered),
                                              len(recovered)),
            "overran": _share(sum(bool(r.get("overran")) for r in rs), n),
            "parts": {p: dict(c) for p, c in by_part.items()},
            "state": meta.get("state", [])}


def label(meta: dict) -> str:
    opts = meta.get("options", {})
    name = meta["machine"].upper()
    if opts.get("reload_every"):
        return f"{name}, reset every {opts['reload_every']:g} s"
    if opts.get("check_points"):
        return f"{name}, check points"
    return name


def command(meta: dict) -> str:
    """The command that runs (or resumes) the campaign of ``meta``."""
    opts = meta.get("options", {})
    extra = (f" --reload-every {opts['reload_every']:g}" if opts.get("reload_every") else "") \
        + (" --check-points" if opts.get("check_points") else "")
    return (f"alpha69 upsets --machine {meta['machine']} --fc {meta['fc']} --maneuver "
            f"{meta['maneuver']} --seconds {meta['seconds']:g} --observe {meta['observe']:g} "
            f"--seed {meta['seed']}{extra}")


def verdict(share: dict) -> str:
    """confirmed / refuted / partly, from a share's 95 % interval (``CONFIRM``, ``REFUTE``)."""
    if share["n"] == 0:
        return "not tested (no case)"
    lo, hi = share["ci"]
    return "confirmed" if lo >= CONFIRM else "refuted" if hi < REFUTE else "partly"


def pct(share: dict) -> str:
    lo, hi = share["ci"]
    return f"{100 * share['fraction']:.1f} % [{100 * lo:.1f}, {100 * hi:.1f}]"


def _ms(v) -> str:
    return "-" if v is None else f"{1000 * v:.0f}"


def claims(summaries: list[dict]) -> list[tuple[str, str, str]]:
    """(claim, measured, verdict) of Sections V.3.3 and V.4.1, each from the campaign that bears
    on it: the DDA's without corrections and with each, the WNC's."""
    out = []
    for s in summaries:
        opts, r = s["options"], s["removed"]
        if s["machine"] == "wnc":
            r = s["next_step"]
            out.append(('WNC: "any error caused by noise or power supply transient will be '
                        'corrected the next cycle" (V.4.1)',
                        f"of the {r['n']} upsets that put alpha off by more than "
                        f"{THRESHOLD_DEG} deg, {pct(r)} were right again at the next frame's "
                        "readout", verdict(r)))
        elif opts.get("reload_every"):
            q = s["recovery_s"]
            out.append(('DDA, the periodic reset-and-slew: "no error remains in the computer '
                        'longer than a fixed amount of time" (V.3.3)',
                        f"reset every {opts['reload_every']:g} s: of the {r['n']} upsets that "
                        f"changed anything, {pct(r)} were gone from the state by the end"
                        + (f"; of the {s['alpha_recovered']['n']} that put alpha off, "
                           f"{pct(s['alpha_recovered'])} had it back by the end"
                           if "alpha_recovered" in s else "")
                        + (f", within {1000 * q[99]:.0f} ms in 99 % of them" if q else ""),
                        # the claim is about errors in the computer: judged by alpha, and by
                        # the whole state (which also holds the R remainders, below one
                        # increment), both stated
                        f"{verdict(s['alpha_recovered'])} by alpha; {verdict(r)} by the whole "
                        "state" if "alpha_recovered" in s else verdict(r)))
        elif opts.get("check_points"):
            out.append(('DDA, check points: "If any errors have been made, they are '
                        'corrected" (V.3.3)',
                        f"of the {r['n']} upsets that changed anything, {pct(r)} were gone "
                        "from the state by the end", verdict(r)))
        else:
            r = s["remains"]
            out.append(('DDA: "when an error goes in, it remains in" (V.3.3)',
                        f"of the {r['n']} upsets that changed anything, {pct(r)} left the "
                        "state different at the end of the flight", verdict(r)))
    return out


def markdown(summaries: list[dict], figure: str) -> str:
    """docs/faults.md's "Upsets" section from the campaigns' ``summary``; ``figure``: the PNG's
    name beside the page."""
    L = ["## Upsets", ""]
    L.append("One bit of the machine's writable state inverted at one clock (the lane engine's "
             "flips: after the edge that ends that run clock), the bit drawn uniformly from all "
             "state bits, so each part is hit by its share, at a clock drawn uniformly over the "
             "window; the flight goes on for the observation time after it. Lane 0 of each pass "
             "is the fault-free machine; each upset lane is compared with it at every step "
             "read after the upset (WNC: each frame's alpha word; DDA: the D/A word at every "
             "cycle end). State: every flip-flop (the DDA's check port left out: simulation "
             "only), the scratchpad, the DDA's increment memory, Y and R shift registers and "
             "whole words; not the ROMs, nor the DDA's A/D memory (docs/interpretations.md "
             "G5).")
    L += ["", "| machine | part | bits | share |", "|---|---|---:|---:|"]
    seen = set()
    for s in summaries:
        if s["machine"] in seen:
            continue
        seen.add(s["machine"])
        total = sum(b for _, b in s["state"])
        L += [f"| {s['machine'].upper()} | {p} | {b} | {100 * b / total:.1f} % |"
              for p, b in s["state"]]
    L += ["", f"Classes: **no effect** (alpha within {THRESHOLD_DEG} deg of the fault-free "
          "alpha at every step, and the state at the end the fault-free one: scratchpad and "
          "registers; the DDA's Y, R, whole words, increments and D/A registers), **latent** "
          "(alpha within the threshold throughout, the state at the end different: the error is "
          f"in, unseen), **recovered** (off by more than {THRESHOLD_DEG} deg, then within it "
          f"again for good, the flight's last {RECOVERED_MARGIN_S:g} s included; time until "
          "recovered: from the upset to the read of the first step after the last one off), "
          f"**not recovered** (off within the flight's last {RECOVERED_MARGIN_S:g} s). Each "
          "fraction with its 95 % Wilson interval.", ""]
    L += ["| campaign | upsets | " + " | ".join(CLASSES) + " | time until recovered (ms): "
          "median / 90 % / 99 % |", "|---|---:|" + "---|" * len(CLASSES) + "---|"]
    for s in summaries:
        q = s["recovery_s"]
        rec = " / ".join(_ms(q[k]) for k in (50, 90, 99)) if q else "-"
        L.append(f"| {s['label']} | {s['upsets']} | "
                 + " | ".join(pct(s["classes"][c]) for c in CLASSES) + f" | {rec} |")
    L += ["", f"![time until recovered]({figure})", "",
          "The figure and the table: each campaign, the command that ran it and its flight (the "
          "window the upsets land in, then the observation):", ""]
    L += [f"- {s['label']}: `{s['command']}` ({s['flight']})" for s in summaries]
    for s in summaries:
        L += ["", f"Classes by part, {s['label']}:", "",
              "| part | upsets | " + " | ".join(CLASSES) + " |",
              "|---|---:|" + "---:|" * len(CLASSES)]
        for p, _ in s["state"]:
            c = s["parts"].get(p, {})
            L.append(f"| {p} | {sum(c.values())} | " + " | ".join(str(c.get(k, 0))
                                                                 for k in CLASSES) + " |")
        extra = []
        if s["restored_after_recovery"]["n"]:
            extra.append(f"the state restored at the end in {pct(s['restored_after_recovery'])}"
                         " of the recovered ones")
        if s["overran"]["k"]:
            extra.append(f"a frame overran after {pct(s['overran'])} of the upsets")
        if extra:
            L += ["", "; ".join(extra)[0].upper() + "; ".join(extra)[1:] + "."]
    cl = claims(summaries)
    if cl:
        L += ["", "Section V.4.1's claims, judged on these intervals (confirmed: the interval "
              f"above {100 * CONFIRM:.0f} %; refuted: below {100 * REFUTE:.0f} %; else partly):",
              "", "| claim | measured | verdict |", "|---|---|---|"]
        L += [f"| {c} | {m} | {v} |" for c, m, v in cl]
    return "\n".join(L) + "\n"


def plot(summaries: list[dict], path) -> None:
    """Histogram and CDF of the time until recovered, one curve per campaign (PNG)."""
    plt = pyplot()
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.2))
    times = [(s["label"], np.asarray(s["recovered_times"], float)) for s in summaries]
    allt = np.concatenate([t for _, t in times if len(t)] or [np.array([1e-3, 1.0])])
    bins = np.logspace(np.log10(max(allt.min(), 1e-4)), np.log10(max(allt.max(), 1e-3)) + 0.05,
                       40)
    for name, t in times:
        if not len(t):
            ax2.plot([], [], label=f"{name} (none recovered)")
            ax1.plot([], [], label=f"{name} (0)")
            continue
        ax1.hist(t, bins=bins, histtype="step", label=f"{name} ({len(t)})")
        ax2.step(np.sort(t), np.arange(1, len(t) + 1) / len(t), where="post", label=name)
    for ax in (ax1, ax2):
        ax.set_xscale("log")
        ax.set_xlabel("time until recovered (s)")
        ax.grid(True, which="both", alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=8)
    ax1.set_ylabel("upsets")
    ax2.set_ylabel("fraction of the recovered upsets")
    fig.suptitle("Upsets that put alpha off by more than 0.1 deg and recovered")
    fig.tight_layout()
    save_figure(fig, path)
    plt.close(fig)
