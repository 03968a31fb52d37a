"""The DDA's alpha error split by source (report Section V.3.5 against the target of IV.4;
issue 20): ``alpha69 dda-budget`` writes the tables of docs/dda-alpha.md.

Each source is measured by switching it off and flying the flight again: the machine's sources
in the switchable twin of the golden model (``sim.studies.dda_switch``: every copy of the patch
in one batch, the copy with nothing switched off being the golden model itself), the equations'
in the float twin (the patch's equations solved exactly at every sample, the weight held). A
machine source's share is alpha(all on) - alpha(that source off); the equations' are the float
twin's steps from the patch's equations to the fit's quartics to the truth; what the ideal
machine (every machine source off) still differs from its own equations by is the loop's
dynamics. The sum of the shares against the total (alpha - true alpha) leaves the interaction
term, given beside it: the sources are not independent (switching one off changes the
remainders every other stream carries).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from alpha69.isa.dda.tables import BIT_TIMES, CLOCK_HZ, CYCLE_SECONDS
from alpha69.sim.loop.flights import DEFAULT_FLIGHTS, FlightSpec, fly, frame_samples
from alpha69.sim.loop.metrics import settle_index, target_deg
from alpha69.sim.machines.dda.fly import (FRAME_CYCLES, RECORD_CHANNELS, AlphaProgram,
                                          cycles_of, reset_point)
from alpha69.sim.studies.dda_switch import SwitchDDA, Switches
from alpha69.sim.world.channels import G

__all__ = ["SOURCES", "Budget", "budget", "render", "CHUNK", "FIRST_PATCH",
           "INTERACTION_RMS_DEG"]

CHUNK = 512                 # cycles of A/D words made at a time (memory, not speed)
# the first patch (build_patch's options): the report's 0.025 deg alpha increment, the quartic's
# Taylor quadratics in Mach, the coarse elevator and Mach counts (docs/interpretations.md B-1..3)
FIRST_PATCH = {"alpha_q": 512, "mach_polys": "taylor", "de_fine": 1, "mach_fine": False}
# the sources sum to the total within this (rms of the interaction term, either way of
# measuring them; docs/dda-alpha.md; tests/test_dda_budget.py)
INTERACTION_RMS_DEG = 0.1
LIMIT_WINDOW = 32           # cycles: the alpha servo's limit cycle averaged out (centred)
STREAM_UNITS = ("sd2", "sd1a", "sd1b", "pa1", "pa2", "pb", "pc", "pd")
CHAIN_PREFIXES = ("cz0_", "cz1_", "cze_")

# key -> what is switched off (the machine's, then the equations'); labels for the tables
SOURCES = {
    "products": "C_z streams: remainders of the s(alpha) chain, the Mach chains, the products",
    "followers": "the follower servos' one increment a cycle (sum1, sum2, sum3, sum5)",
    "divider": "the divider and the Az count: CZW's increments (den, quot, czp), W Az/S's "
               "(fw, the Az count: one count is one increment of its register) and its servo's "
               "limit cycle",
    "servo": "the alpha servo's limit cycle (one alpha increment a cycle of the sign of e; "
             "off: averaged over 32 cycles)",
    "weight": "the weight loop (Method II's alpha_i moving W)",
    "ad": "the other A/D counts and the per-word-time sampling",
    "word": "the 20-bit word: scale constants and initial values rounded",
    "dynamics": "the loop's dynamics (the ideal machine against its own equations)",
    "quadratics": "the Mach polynomials of the patch against the fit's quartics",
    "fit": "the C_z fit and Method III's terms (quartic model against the aircraft)",
}
MACHINE_SOURCES = ("products", "followers", "divider", "servo", "weight", "ad", "word")
SWITCHED = tuple(k for k in MACHINE_SOURCES if k != "servo")     # a copy each


@dataclass
class Budget:
    """One flight's budget: per source (and ``total``, ``sum``, ``interaction``) the alpha
    error series in degrees after the settling time, and the flight's target."""
    label: str
    target: float
    series: dict
    dc: float

    def stats(self, key: str) -> tuple[float, float]:
        e = self.series[key]
        return float(np.sqrt(np.mean(e ** 2))), float(np.max(np.abs(e)))


def variant_keys(variant: str) -> tuple:
    """The machine sources a copy switches off: 'none', 'all', 'off:KEY' (that one),
    'only:KEY' (every one but that)."""
    if variant in ("none", "all"):
        return () if variant == "none" else MACHINE_SOURCES
    how, key = variant.split(":")
    return (key,) if how == "off" else tuple(k for k in MACHINE_SOURCES if k != key)


def _switches(variant: str, slots: dict, patch) -> Switches:
    """The switches of a copy (``variant_keys``), by slot."""
    sw = Switches()
    keys = variant_keys(variant)
    y0 = {n: patch.exact.get(n, {}) for n in slots}
    for k in keys:
        if k == "products":
            sw.exact |= {slots[n] for n in slots if n in STREAM_UNITS or
                         n.startswith(CHAIN_PREFIXES)}
        elif k == "followers":
            sw.exact |= {slots[n] for n in ("sum1", "sum2", "sum3", "sum5")}
        elif k == "divider":
            sw.exact |= {slots[n] for n in ("den", "quot", "czp", "fw") if n in slots}
            sw.exact_channels.add(0)
            # one czs increment moves q CZW by den's Y / p of the register's unit
            sw.prop[slots["czs"]] = 0.5 / (abs(patch_y0(patch, "den")) / 2 ** 20)
        elif k == "servo":
            # one alpha increment moves e by the two halves' c1 s'/2 products
            sens = 2 * abs(patch_y0(patch, "sd1a") * patch_y0(patch, "pa1")) / 2 ** 40
            sw.prop[slots["aerr"]] = 0.5 / max(sens, 1e-6)
            # (alone, with e's inputs whole increments, this is the sign: the limit cycle's
            # share is measured by averaging it out, see budget())
        elif k == "weight" and "wl" in slots:
            sw.off.add(slots["wl"])
        elif k == "ad":
            sw.exact_channels |= set(range(1, 15))
        elif k == "word":
            sw.q = {slots[n]: v["q"] for n, v in y0.items() if "q" in v}
            sw.y0 = {slots[n]: v["y"] for n, v in y0.items() if "y" in v}
    return sw


def patch_y0(patch, name: str) -> float:
    return patch.exact[name]["y"]


def _ad_words(patch, rec, cycles: int, exact: bool) -> np.ndarray:
    """(cycles, 15) A/D words: cycle k + 1's, as ``fly.ad_events`` writes them (channel c
    sampled at its word time and rounded to its count), or (``exact``) unrounded and sampled
    at the cycle's start."""
    t = rec["t"] - rec["t"][0]
    out = np.zeros((cycles, 15))
    k = np.arange(cycles)
    for name, (ch, scale_name) in patch.channels.items():
        src, factor = RECORD_CHANNELS[name]
        tk = k * CYCLE_SECONDS + (0 if exact else ch * BIT_TIMES / CLOCK_HZ)
        val = np.interp(tk, t, rec[src] * factor) / getattr(patch.scales, scale_name)
        out[:, ch] = val if exact else np.clip(np.rint(val), -(1 << 19), (1 << 19) - 1)
    return out


def _solve(b0, b1, s, czw) -> np.ndarray:
    """The alpha where b0 + b1 s(alpha) = czw, every sample at once (bisection, C_z falls with
    alpha)."""
    lo, hi = np.full_like(czw, -0.45), np.full_like(czw, 0.45)
    flo = b0 + b1 * s(lo) - czw
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        fm = b0 + b1 * s(mid) - czw
        same = (fm > 0) == (flo > 0)
        lo, flo, hi = np.where(same, mid, lo), np.where(same, fm, flo), np.where(same, hi, mid)
    return 0.5 * (lo + hi)


def float_twin(fit, patch, rec, quartic: bool) -> np.ndarray:
    """Method III's alpha at the samples with the weight held at W: the patch's own Mach
    polynomials, or (``quartic``) the fit's quartics."""
    # deferred: the polynomial helper lives with the patch writer
    from alpha69.firmware.dda.alpha import poly
    m = patch.model
    c0, c1, cde = ((poly(fit.c[k]) for k in ("c0", "c1", "cde")) if quartic else
                   (m["c0"], m["c1"], m["cde"]))
    u = (rec["mach"] - m["mc"]) / m["mr"]
    czw = (fit.weight * rec["az"] / G - m["zt"]) / (rec["qbar"] * fit.wing_area)
    b0 = c0(u) + cde(u) * rec["de"] + m["f0"] * m["df"]
    b1 = c1(u) + m["f1"] * m["df"]
    return _solve(b0, b1, m["s"], czw)


def budget(fit, specs=DEFAULT_FLIGHTS, options=None, progress=None, records=None,
           alone: bool = True) -> list:
    """The budget of every flight of ``specs`` (FlightSpec), the patch built with ``options``
    (``build_patch``'s); ``records``: the flights' sensor records if already flown. One batch:
    per flight, the patch with nothing off, with each machine source off, (``alone``) with each
    on alone, and with all off."""
    # deferred: the patch compiler and the D/A scale are needed only when a budget runs
    from alpha69.firmware.dda.alpha import ALPHA_FS
    program = AlphaProgram(fit, dict(options or {}))
    variants = (("none",) + tuple(f"off:{k}" for k in SWITCHED) +
                (tuple(f"only:{k}" for k in MACHINE_SOURCES) if alone else ()) + ("all",))
    flights, programs, switches, lanes = [], [], [], []
    for i, spec in enumerate(specs):
        rec_full = records[i] if records is not None else fly(spec)
        rec = frame_samples(rec_full)
        patch, cp = program.patch(reset_point(rec_full))
        slots = {u.name: u.slot for u in cp.units}
        cycles = cycles_of(len(rec))
        idx = np.clip(np.rint(np.arange(len(rec)) * FRAME_CYCLES).astype(int) + 1, 0, cycles)
        flights.append((spec, rec_full, rec, patch, slots, cycles, idx))
        for v in variants:
            programs.append(cp.program)
            switches.append(_switches(v, slots, patch))
            lanes.append((i, v))
    engine = SwitchDDA(programs, switches)
    watch = [flights[i][4]["alpha"] for i, _ in lanes]
    half = LIMIT_WINDOW // 2
    longest = max(f[5] for f in flights)
    words = [(_ad_words(f[3], f[1], f[5], False), _ad_words(f[3], f[1], f[5], True))
             for f in flights]
    out = [np.array([[p.y0[w] for p, w in zip(programs, watch)]], float)]   # cycle 0
    for k0 in range(0, longest, CHUNK):
        k1 = min(longest, k0 + CHUNK)
        ad = np.zeros((k1 - k0, len(lanes), 15))
        for j, (i, v) in enumerate(lanes):
            rounded, exact = words[i]
            kk = np.minimum(np.arange(k0, k1), len(rounded) - 1)
            ad[:, j] = rounded[kk]
            ch = switches[j].exact_channels
            if ch:
                cols = sorted(ch)
                ad[:, j, cols] = exact[kk][:, cols]
        out.append(engine.run(ad, watch))
        if progress:
            progress((k1 - k0) / longest)
    out = np.concatenate(out)
    results = []
    lsb = ALPHA_FS / (1 << 19)
    k_settle = settle_index()
    for i, (spec, _full, rec, patch, slots, _cycles, idx) in enumerate(flights):
        alpha = {v: out[idx, j] * lsb for j, (fi, v) in enumerate(lanes) if fi == i}
        j0 = lanes.index((i, "none"))
        # the limit cycle switched off: alpha averaged over LIMIT_WINDOW cycles about the sample
        lo, hi = np.maximum(idx - half, 0), np.minimum(idx + half, len(out))
        csum = np.concatenate([[0.0], np.cumsum(out[:, j0])])
        alpha["servo"] = (csum[hi] - csum[lo]) / (hi - lo) * lsb
        true = rec["alpha"]
        twin = float_twin(fit, patch, rec, quartic=False)
        quart = float_twin(fit, patch, rec, quartic=True)
        alpha["off:servo"] = alpha.pop("servo")
        # a source's share two ways: everything on less that one off; that one alone on
        # less everything off
        series = {k: alpha["none"] - alpha[f"off:{k}"] for k in MACHINE_SOURCES}
        if alone:
            series.update({f"alone:{k}": alpha[f"only:{k}"] - alpha["all"]
                           for k in MACHINE_SOURCES})
        series["dynamics"] = alpha["all"] - twin
        series["quadratics"] = twin - quart
        series["fit"] = quart - true
        series["total"] = alpha["none"] - true
        equations = series["dynamics"] + series["quadratics"] + series["fit"]
        series["sum"] = sum(series[k] for k in MACHINE_SOURCES) + equations
        series["interaction"] = series["total"] - series["sum"]
        if alone:
            series["alone:sum"] = (sum(series[f"alone:{k}"] for k in MACHINE_SOURCES)
                                   + equations)
            series["alone:interaction"] = series["total"] - series["alone:sum"]
        series = {k: np.degrees(v[k_settle:]) for k, v in series.items()}
        results.append(Budget(spec.label, target_deg(float(np.min(rec["vt"]))), series,
                              patch.scales.dc))
        results[-1].alpha_none = alpha["none"]          # for the engine's check
        results[-1].overflow = bool(engine.overflow[[j for j, (fi, _) in enumerate(lanes)
                                                     if fi == i]].any())
    return results


def render(results, command: str) -> str:
    """One table per flight: each source's share (rms / peak, degrees of alpha) switched off
    from the whole machine and switched on alone in the ideal one, the sums of the shares, the
    measured total and the interaction terms (total - sum)."""
    out = [f"Generated by `{command}`; the default flights (cut as the command says), perfect sensors, still air; "
           "degrees of alpha after the first 0.5 s. 'off': alpha with everything on less alpha "
           "with that source switched off; 'alone': alpha with only that source on less alpha "
           "with every machine source off (the machine's sources in the golden model's "
           "switchable twin, `sim/studies/dda_switch.py`; the equations' in the float twin, "
           "the same in both columns).", ""]
    for b in results:
        rms, peak = b.stats("total")
        verdict = "meets" if peak <= b.target else "misses"
        both = "alone:sum" in b.series
        out += [f"**{b.label}** (target +-{b.target:g} deg: {verdict}; loop C_z increment "
                f"{b.dc:.4f})", "", "| source | off: rms / peak |" + (
                    " alone: rms / peak |" if both else ""), "|---|---|" + ("---|" if both else "")]

        def cell(key):
            if not both:
                return ""
            z = b.stats(key if key in b.series else key.split(":")[1])
            return f" {z[0]:.3f} / {z[1]:.3f} |"
        for k, label in SOURCES.items():
            a = b.stats(k)
            out.append(f"| {label} | {a[0]:.3f} / {a[1]:.3f} |" + cell(f"alone:{k}"))
        rows = (("sum", "alone:sum", "**sum of the sources**"),
                ("total", "total", "**measured total** (alpha - true alpha)"),
                ("interaction", "alone:interaction", "interaction (total - sum)"))
        for k1, k2, label in rows:
            a = b.stats(k1)
            out.append(f"| {label} | {a[0]:.3f} / {a[1]:.3f} |" + cell(k2 if ":" in k2 else
                                                                      "x:" + k2))
        out.append("")
    return "\n".join(out).rstrip()


def quick_specs(seconds: float | None, fc: int | None):
    """The default flights, or one flight condition's, cut to ``seconds``."""
    specs = [s for s in DEFAULT_FLIGHTS if fc is None or s.fc == fc]
    if seconds is not None:
        specs = [FlightSpec(s.fc, s.maneuver, min(s.seconds, seconds)) for s in specs]
    return specs
