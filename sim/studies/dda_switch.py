"""The DDA with its sources of error switchable, for the error budget (report Section V.3; issue
20, ``sim.studies.dda_budget``): many copies of the alpha patch at once, each with its own
program and its own set of sources switched off, in numpy floats.

With nothing switched off a copy is the golden model (``isa.dda.golden``) term for term (the
integrator's four adders, the R register's overflow as the output increment, the servo's sign,
the increment generator's one count a cycle), for A/D words written at cycle boundaries, which
is how ``sim.machines.dda.fly`` writes them (channel c's word at the start of its own word time
c, where the generator reads it). Per unit a copy may instead be

- ``exact``: an integrator that sends the real-valued increment (R + dx Y + trapezoid) / p and
  keeps no remainder; a follower servo that sends its whole register (no one-a-cycle limit);
- ``prop``: a loop servo (the alpha servo, the divider) whose output is ``gain x register``
  clipped to one increment a cycle, instead of the register's sign (no limit cycle when its
  inputs are real-valued);
- ``off``: a unit that sends nothing (the weight loop held: the weight stays W0);

and per channel ``exact``: the A/D word is the unrounded value and the generator sends the
real-valued step towards it, at most one count a cycle. Scale constants and initial values may
be given unrounded (the 20-bit word's rounding switched off). Nothing wraps: the patch is
scaled so that no register leaves its word (the golden model's alarm says so), and a copy whose
register would have wrapped is flagged in ``overflow``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from alpha69.isa.dda.golden import decode_program

__all__ = ["Switches", "SwitchDDA"]


@dataclass
class Switches:
    """What one copy switches off (by slot): see the module's docstring."""
    exact: set = field(default_factory=set)
    prop: dict = field(default_factory=dict)          # slot -> gain (increments per register unit)
    off: set = field(default_factory=set)
    exact_channels: set = field(default_factory=set)
    q: dict = field(default_factory=dict)             # slot -> unrounded q
    y0: dict = field(default_factory=dict)            # slot -> unrounded initial Y


class SwitchDDA:
    """``n`` copies (``programs``, ``switches``: one each), at reset. ``run(ad, record)``: one
    cycle per row of ``ad`` (cycles x n x 15 words), the Y of the slots ``watch`` recorded at
    the end of the cycles ``record`` (cycle 0 being the power-up load cycle)."""

    def __init__(self, programs, switches):
        n = len(programs)
        p0 = getattr(programs[0], "params", None)
        bits = getattr(p0, "word_bits", 20)
        self.units = getattr(p0, "units", 48)
        self.integrators = getattr(p0, "integrators", 32)
        self.channels = getattr(p0, "channels", 15)
        self.ch_base = self.units
        self.dt_addr = getattr(p0, "inc_addrs", 64) - 1
        self.lo, self.hi = -float(1 << (bits - 1)), float((1 << (bits - 1)) - 1)
        self.span = float(1 << bits)
        U = self.units
        self.n = n
        self.addr = np.zeros((n, U, 4), np.int64)
        self.sign = np.zeros((n, U, 4))
        self.trap = np.zeros((n, U), bool)
        self.gated = np.zeros((n, U), bool)
        for i, prog in enumerate(programs):
            for u, (ins, trap, check) in enumerate(decode_program(prog)):
                if check is not None:
                    raise ValueError("the budget's engine does not model check points")
                for j, src in enumerate(ins):
                    if src is not None:
                        self.addr[i, u, j], self.sign[i, u, j] = src
                self.trap[i, u] = trap
                self.gated[i, u] = ins[0] is not None
        self.q = np.array([p.scale for p in programs], float).reshape(n, U)
        self.qh = np.floor(self.q / 2)                    # q >> 1
        self.y0 = np.array([p.y0 for p in programs], float).reshape(n, U)
        self.r0 = np.array([p.r0 for p in programs], float).reshape(n, U)
        self.w0 = np.array([p.w0 for p in programs], float).reshape(n, self.channels)
        self.exact = np.zeros((n, U), bool)
        self.gain = np.zeros((n, U))
        self.off = np.zeros((n, U), bool)
        self.exact_ch = np.zeros((n, self.channels), bool)
        for i, sw in enumerate(switches):
            for u in sw.exact:
                self.exact[i, u] = True
            for u, g in sw.prop.items():
                self.gain[i, u] = g
            for u in sw.off:
                self.off[i, u] = True
            for c in sw.exact_channels:
                self.exact_ch[i, c] = True
            for u, v in sw.q.items():
                self.q[i, u] = v
                self.qh[i, u] = v / 2
            for u, v in sw.y0.items():
                self.y0[i, u] = v
        self.y = self.y0.copy()
        self.r = self.r0.copy()
        self.w = self.w0.copy()
        self.inc = np.zeros((n, self.dt_addr + 1))
        self.inc[:, self.dt_addr] = 1.0
        self.overflow = np.zeros(n, bool)
        self.rows = np.arange(n)[:, None]
        self.cycle = 0

    def run(self, ad: np.ndarray, watch) -> np.ndarray:
        """One cycle per row of ``ad`` (n x 15 A/D words each), continuing from the last cycle
        run (the copies are loaded at construction, cycle 0). Returns, at the end of each of
        these cycles, the Y of copy i's slot ``watch[i]``: (len(ad), n)."""
        out = np.empty((len(ad), self.n))
        cols = np.asarray(watch)
        for k, row in enumerate(ad):
            self._cycle(row)
            self.cycle += 1
            out[k] = self.y[np.arange(self.n), cols]
        return out

    def _flags(self) -> None:
        """Per unit: does any copy switch it (the common case, none, takes the short path)."""
        self.any_exact = self.exact.any(axis=0)
        self.any_gain = (self.gain > 0).any(axis=0)
        self.any_off = self.off.any(axis=0)
        self.any_trap = self.trap.any(axis=0)
        self.any_gated = self.gated.any(axis=0)
        self.any_exact_ch = self.exact_ch.any(axis=0)

    def _cycle(self, ad) -> None:
        if not hasattr(self, "any_exact"):
            self._flags()
        inc, rows, lo, hi, span = self.inc, self.rows, self.lo, self.hi, self.span
        for u in range(self.units):
            vals = inc[rows, self.addr[:, u, :]] * self.sign[:, u, :]
            dx, dy1, dy2 = vals[:, 0], vals[:, 1], vals[:, 2]
            y, q = self.y[:, u], self.q[:, u]
            y2 = y + (dy1 + dy2) * q
            if u < self.integrators:
                t = self.r[:, u] + dx * y
                k3 = (t > hi).astype(float) - (t < lo)
                trap = (np.where(self.trap[:, u], dx * (dy1 + dy2) * self.qh[:, u], 0.0)
                        if self.any_trap[u] else 0.0)
                r2 = t - k3 * span + trap
                k4 = (r2 > hi).astype(float) - (r2 < lo)
                r2 = r2 - k4 * span
                dz = np.clip(k3 + k4, -1, 1)
                if self.any_exact[u]:      # the real-valued increment, no remainder kept
                    ex = self.exact[:, u]
                    dz = np.where(ex, (t + trap) / span, dz)
                    r2 = np.where(ex, 0.0, r2)
                self.r[:, u] = r2
                new_y = y2
            else:
                new_y = y2 + vals[:, 3] * q
                # the register's sign; a register holding a fraction (a switched-off stream
                # upstream) sends it once it reaches half an increment, so that a quantized
                # servo re-quantizes a real-valued input (integers: the golden model's sign)
                dz = np.where(np.abs(new_y) >= 0.5, np.sign(new_y), 0.0)
                if self.any_gain[u]:
                    g = self.gain[:, u]
                    dz = np.where(g > 0, np.clip(g * new_y, -1.0, 1.0), dz)
                if self.any_exact[u]:
                    dz = np.where(self.exact[:, u], new_y, dz)
                if self.any_gated[u]:
                    dz = np.where(self.gated[:, u], dz * dx, dz)
            if self.any_off[u]:
                dz = np.where(self.off[:, u], 0.0, dz)
            if u < self.channels:
                c = self.ch_base + u
                w = self.w[:, u] + inc[:, c]
                self.w[:, u] = w
                d = ad[:, u] - w
                inc[:, c] = (np.where(self.exact_ch[:, u], np.clip(d, -1.0, 1.0), np.sign(d))
                             if self.any_exact_ch[u] else np.sign(d))
            self.y[:, u] = new_y
            inc[:, u] = dz
        self.overflow |= ((self.y < lo) | (self.y > hi)).any(axis=1)
