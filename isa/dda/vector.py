"""Many independent DDAs at once (report Section V.3), vectorised with numpy: the golden model's
twin for sweeps (many initial values, scale constants or inputs in one run). Each machine may
have its own program. Bit-exact with ``golden.DDA`` (``tests/test_dda_golden.py`` checks it unit
by unit) for A/D words that change at cycle boundaries: ``ad[k]`` is written before cycle
``k + first`` starts, for every machine and channel.

The arithmetic is ``tables.integrator_step`` / ``servo_step`` / ``generator_step`` written
over arrays: the same wraps, overflow directions and flags, term for term.
"""

from __future__ import annotations

import numpy as np

from alpha69.isa.dda.golden import decode_program
from alpha69.isa.dda.tables import CHANNELS, DA_CHANNELS, DA_NONE, DDAProgram

__all__ = ["DDAVector"]


class DDAVector:
    """``n`` DDAs (``programs``: a list of DDAProgram), all at reset. ``run(cycles, ad=...)``
    advances them together; the state is in the arrays ``y``, ``r`` (n x 48), ``w`` (n x 15),
    ``inc`` (n x 64), ``da`` (n x 8), ``alarm`` (n). All the programs are for one machine
    (``DDAProgram.params``; a variant's sizes replace 48 and 64)."""

    def __init__(self, programs: list[DDAProgram]):
        n = len(programs)
        self.n = n
        self.params = mp = programs[0].params
        if any(q.params != mp for q in programs):
            raise ValueError("the programs of one DDAVector are for one machine (params)")
        units, addrs = mp.units, mp.inc_addrs
        self.addr = np.zeros((n, units, 4), np.int64)
        self.sign = np.zeros((n, units, 4), np.int64)     # 0: not connected
        self.trap = np.zeros((n, units), bool)
        self.dx_gate = np.zeros((n, units), bool)         # servo dx connected
        self.check_on = np.zeros((n, units), bool)        # D18: a check-point source
        self.check_addr = np.zeros((n, units), np.int64)
        for i, p in enumerate(programs):
            for u, (ins, trap, check) in enumerate(decode_program(p.check())):
                if check is not None:
                    self.check_on[i, u], self.check_addr[i, u] = True, check
                for j, src in enumerate(ins):
                    if src is not None:
                        self.addr[i, u, j], self.sign[i, u, j] = src
                self.trap[i, u] = trap
                self.dx_gate[i, u] = ins[0] is not None
        self.q = np.array([p.scale for p in programs], np.int64).reshape(n, units)
        self.y0 = np.array([p.y0 for p in programs], np.int64).reshape(n, units)
        self.r0 = np.array([p.r0 for p in programs], np.int64).reshape(n, units)
        self.w0 = np.array([p.w0 for p in programs], np.int64).reshape(n, CHANNELS)
        self.da_map = np.array([p.da_map for p in programs], np.int64).reshape(n, DA_CHANNELS)
        self.y = np.zeros((n, units), np.int64)
        self.r = np.zeros((n, units), np.int64)
        self.w = np.zeros((n, CHANNELS), np.int64)
        self.ad = np.zeros((n, CHANNELS), np.int64)
        self.inc = np.zeros((n, addrs), np.int64)
        self.inc[:, mp.dt_addr] = 1
        self.cp = np.zeros((n, addrs), bool)
        self.da = np.zeros((n, DA_CHANNELS), np.int64)
        self.alarm = np.zeros(n, bool)
        self.cycle = 0
        self._rows = np.arange(n)

    def _wrap(self, v):
        lo = self.params.word_min
        return ((v - lo) & self.params.word_mask) + lo

    def _out(self, v):
        return (v < self.params.word_min) | (v > self.params.word_max)

    def _direction(self, v):
        return ((v > self.params.word_max).astype(np.int64)
                - (v < self.params.word_min).astype(np.int64))

    def run(self, cycles: int, ad: np.ndarray | None = None, reload=(), on_cycle=None) -> None:
        """``ad``: None, or an array (cycles, n, 15) of A/D words, row k written before the
        k-th of these cycles. ``on_cycle(self)`` is called at every cycle end."""
        reload = set(reload)
        for k in range(cycles):
            if ad is not None:
                self.ad[:] = ad[k]
            if self.cycle == 0 or self.cycle in reload:
                self._load()
            else:
                self._compute()
            self.cycle += 1
            if on_cycle is not None:
                on_cycle(self)

    def _load(self) -> None:
        self.y[:] = self.y0
        self.r[:] = self.r0
        self.w[:] = self.w0
        self.inc[:] = 0
        self.inc[:, self.params.dt_addr] = 1
        self.cp[:] = True
        self.cp[:, self.params.dt_addr] = False
        self._latch_da(range(self.params.units))

    def _latch_da(self, units) -> None:
        for j in range(DA_CHANNELS):
            m = self.da_map[:, j]
            on = m != DA_NONE
            if on.any():
                sel = np.where(on, m, 0)
                self.da[:, j] = np.where(on, self.y[self._rows, sel], self.da[:, j])

    def _compute(self) -> None:
        rows, inc = self._rows, self.inc
        _wrap, _out, _direction = self._wrap, self._out, self._direction
        base = self.params.channel_base
        for u in range(self.params.units):
            vals = inc[rows[:, None], self.addr[:, u, :]] * self.sign[:, u, :]
            checked = self.check_on[:, u] & self.cp[rows, self.check_addr[:, u]]
            dx, dy1, dy2, dy3 = vals.T
            y, r, q = self.y[:, u], self.r[:, u], self.q[:, u]
            y1 = y + dy1 * q
            v = _out(y1)
            y1 = _wrap(y1)
            y2 = y1 + dy2 * q
            v |= _out(y2)
            y2 = _wrap(y2)
            if u < self.params.integrators:
                t = r + dx * y
                k3 = _direction(t)
                t = _wrap(t)
                r2 = t + np.where(self.trap[:, u], dx * (dy1 + dy2) * (q >> 1), 0)
                k4 = _direction(r2)
                r2 = _wrap(r2)
                k = k3 + k4
                dz = np.clip(k, -1, 1)
                lost = np.abs(k) == 2
                new_y, new_r = y2, r2
            else:
                y3 = y2 + dy3 * q
                v |= _out(y3)
                y3 = _wrap(y3)
                sgn = np.sign(y3)
                dz = np.where(self.dx_gate[:, u], sgn * dx, sgn)
                lost = np.zeros(self.n, bool)
                new_y, new_r = y3, r
            new_y = np.where(checked, self.y0[:, u], new_y)      # D18
            if u < CHANNELS:
                w = _wrap(self.w[:, u] + inc[:, base + u])
                self.w[:, u] = w
                ch = np.sign(self.ad[:, u] - w)
                inc[:, base + u] = ch
                self.cp[:, base + u] = _wrap(w + ch) == self.w0[:, u]
            self.y[:, u], self.r[:, u] = new_y, new_r
            inc[:, u] = dz
            self.cp[:, u] = new_y == self.y0[:, u]
            self.alarm |= v | lost
            hit = self.da_map == u
            if hit.any():
                self.da[hit] = np.broadcast_to(new_y[:, None], hit.shape)[hit]
