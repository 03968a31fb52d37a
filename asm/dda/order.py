"""Choosing the DDA's slot numbers (report Section V.3.2, 3.5: the units are "processed
sequentially"; "in any closed-loop computation, there will be at least one integrator whose
inputs were computed during the previous computation cycle").

A unit in slot ``u`` sees this cycle's increment of every unit in a lower slot and of every A/D
channel below ``u``, and last cycle's of itself and of every later unit (``isa/dda/tables.py``,
D6). Integrators take slots 0-31 and servos 32-47, so an integrator's output reaches a servo in
the same cycle and a servo's reaches an integrator one cycle late, whatever the order; inside
each kind the order is ours to choose.

The order is a topological order of the same-cycle graph. Connections are taken in declaration
order; one that would close a loop of same-cycle connections is delayed instead (the loop is
broken at the connection written last), so every delay is explainable by the loop it breaks.
Connections marked ``!`` are taken first and must all be same-cycle: a loop of them, or one the
fixed order or a pinned slot makes impossible, is an error naming it. Slots are then filled in
ascending order from the units whose same-cycle predecessors are placed (declaration order
among them), a unit reading channel ``c`` held back to slot ``c + 1`` while the slots left
allow it.
"""

from __future__ import annotations

from dataclasses import dataclass

from alpha69.isa.dda.tables import REPORT, DDAParams

from alpha69.asm.lexer import AsmError

__all__ = ["Node", "Conn", "assign_slots", "status"]


@dataclass
class Node:
    """A unit to place: its kind, pinned slot (or None) and declaration index."""
    name: str
    kind: str              # "integrator" or "servo"
    pin: int | None
    index: int
    line: int
    col: int


@dataclass
class Conn:
    """One input connection ``src -> dst`` (dst's field ``fld``); ``src`` is a unit name, a
    channel number (int) or "dt"."""
    src: str | int
    dst: str
    fld: str
    required: bool
    index: int             # declaration order
    line: int
    col: int
    name: str = ""         # the source as written (an input's name for a channel)
    same: bool = False     # result: same-cycle
    reason: str = ""       # result: why delayed, or what kind of same-cycle


def _range(kind: str, p: DDAParams = REPORT) -> range:
    return range(0, p.integrators) if kind == "integrator" else range(p.integrators, p.units)


def status(src_addr: int, dst_slot: int, p: DDAParams = REPORT) -> bool:
    """Whether the increment at ``src_addr`` reaches unit ``dst_slot`` in the same cycle (on
    machine ``p``, the report's by default)."""
    if src_addr == p.dt_addr:
        return True
    if src_addr >= p.channel_base:
        return src_addr - p.channel_base < dst_slot
    return src_addr < dst_slot


def assign_slots(nodes: list[Node], conns: list[Conn], file: str,
                 params: DDAParams = REPORT) -> dict[str, int]:
    """Slots for every node (on machine ``params``); sets each connection's ``same`` and
    ``reason``."""
    by_name = {n.name: n for n in nodes}

    def err(c: Conn, msg: str) -> AsmError:
        return AsmError(msg, file=file, line=c.line, column=c.col)

    for c in conns:                                   # requirements the fixed order decides
        if not c.required or not isinstance(c.src, str) or c.src == "dt":
            continue
        s, d = by_name[c.src], by_name[c.dst]
        if c.src == c.dst:
            raise err(c, f"a loop the hardware cannot sequence: {c.dst} -> {c.dst} (a unit "
                         f"sees its own output one cycle late)")
        if s.kind == "servo" and d.kind == "integrator":
            raise err(c, f"{c.src}! cannot be same-cycle into integrator {c.dst!r}: servos "
                         f"(slots {params.integrators}-{params.units - 1}) run after the "
                         f"integrators (0-{params.integrators - 1})")
    _required_loops(conns, by_name, err)
    slots: dict[str, int] = {}
    for kind in ("integrator", "servo"):
        group = [n for n in nodes if n.kind == kind]
        inner = [c for c in conns if isinstance(c.src, str) and c.src in by_name
                 and by_name[c.src].kind == kind and c.dst in by_name
                 and by_name[c.dst].kind == kind and c.src != c.dst]
        slots.update(_place(kind, group, inner, conns, by_name, err, params))
    for c in conns:
        _explain(c, slots, by_name, params)
        if c.required and not c.same:
            what = (f"channel {c.src} is served in word time {c.src}" if isinstance(c.src, int)
                    else f"{c.src!r} runs in slot {slots[c.src]}")
            raise err(c, f"{c.name or c.src}! cannot be same-cycle: {what}, not before "
                         f"{c.dst!r} (slot {slots[c.dst]}; pinned slots decide it)")
    return slots


def _required_loops(conns: list[Conn], by_name: dict[str, Node], err) -> None:
    """Reject a loop of '!' connections, naming it (reported at the connection closing it)."""
    succ: dict[str, list[str]] = {}
    for c in sorted(conns, key=lambda c: c.index):
        if not (c.required and isinstance(c.src, str) and c.src in by_name):
            continue
        path = _path(succ, c.dst, c.src)
        if path is not None:
            loop = " -> ".join([c.src] + path)
            raise err(c, f"a loop the hardware cannot sequence: {loop} (every connection in "
                         f"it is marked '!', but a loop needs one delayed connection)")
        succ.setdefault(c.src, []).append(c.dst)


def _path(succ: dict[str, list[str]], a: str, b: str) -> list[str] | None:
    """A path a -> ... -> b in ``succ`` (breadth first), or None."""
    prev: dict[str, str | None] = {a: None}
    todo = [a]
    while todo:
        nxt = []
        for u in todo:
            if u == b:
                out = [u]
                while prev[out[-1]] is not None:
                    out.append(prev[out[-1]])
                return out[::-1]
            for v in succ.get(u, ()):
                if v not in prev:
                    prev[v] = u
                    nxt.append(v)
        todo = nxt
    return None


def _place(kind: str, group: list[Node], inner: list[Conn], conns: list[Conn],
           by_name: dict[str, Node], err, params: DDAParams = REPORT) -> dict[str, int]:
    slots = {n.name: n.pin for n in group if n.pin is not None}
    # the same-cycle graph: required connections first, then the others in declaration order
    succ: dict[str, list[str]] = {}
    loops: dict[int, list[str]] = {}
    for c in sorted(inner, key=lambda c: (not c.required, c.index)):
        if c.src in slots and c.dst in slots:
            continue                                   # both pinned: the pins decide
        path = _path(succ, c.dst, c.src)
        if path is not None:
            loops[id(c)] = [c.src] + path
            continue
        succ.setdefault(c.src, []).append(c.dst)
    for c in inner:
        if id(c) in loops:
            c.reason = "closes the loop " + " -> ".join(loops[id(c)])
    preds: dict[str, set[str]] = {n.name: set() for n in group}
    for u, vs in succ.items():
        for v in vs:
            preds[v].add(u)
    free = [s for s in _range(kind, params) if s not in slots.values()]
    todo = [n for n in group if n.pin is None]
    # earliest slot: after a channel the unit reads (hard if '!'), after a pinned predecessor
    hard: dict[str, int] = {n.name: 0 for n in todo}
    soft = dict(hard)
    for c in conns:
        if c.dst not in hard:
            continue
        if isinstance(c.src, int):
            lo = c.src + 1
        elif c.src in slots and c.dst in preds and c.src in preds[c.dst]:
            lo = slots[c.src] + 1
        else:
            continue
        soft[c.dst] = max(soft[c.dst], lo)
        if c.required:
            hard[c.dst] = max(hard[c.dst], lo)
    placed = _list_schedule(todo, free, preds, slots, soft, hard)
    if placed is None:
        n = max(todo, key=lambda n: hard[n.name])
        raise _no_order(n, hard, kind, err)
    slots.update(placed)
    return slots


def _no_order(n: Node, hard: dict[str, int], kind: str, err) -> AsmError:
    c = Conn("", n.name, "", True, 0, n.line, n.col)
    return err(c, f"no slot order meets the same-cycle requirements: {n.name!r} must run after "
                  f"slot {hard[n.name] - 1}, and the {kind}s' free slots do not allow it")


def _list_schedule(todo: list[Node], free: list[int], preds: dict[str, set[str]],
                   pinned: dict[str, int], soft: dict[str, int],
                   hard: dict[str, int]) -> dict[str, int] | None:
    """Fill the free slots in ascending order: a unit is ready when its same-cycle
    predecessors are placed and ``hard`` allows the slot; among the ready ones the first
    (declaration order) that ``soft`` also allows, or, when the units left need every slot left,
    the first ready one."""
    placed: dict[str, int] = {}
    left = list(todo)                       # declaration order
    for i, s in enumerate(free):
        if not left:
            break
        ready = [n for n in left if hard[n.name] <= s
                 and all(p in placed or p in pinned for p in preds[n.name])]
        pick = next((n for n in ready if soft[n.name] <= s), None)
        if pick is None and ready and len(left) >= len(free) - i:
            pick = ready[0]
        if pick is not None:
            placed[pick.name] = s
            left.remove(pick)
    return placed if not left else None


def _explain(c: Conn, slots: dict[str, int], by_name: dict[str, Node],
             p: DDAParams = REPORT) -> None:
    dst = slots[c.dst]
    if c.src == "dt":
        c.same, c.reason = True, "constant"
        return
    if isinstance(c.src, int):
        c.same = status(p.channel_base + c.src, dst, p)
        if not c.same:
            c.reason = f"channel {c.src} is served in word time {c.src}, after slot {dst}"
        return
    c.same = status(slots[c.src], dst, p)
    if c.same:
        c.reason = ""
    elif c.reason:
        return
    elif c.src == c.dst:
        c.reason = "the unit's own output"
    elif by_name[c.src].kind != by_name[c.dst].kind:
        c.reason = "servos run after the integrators"
    else:
        c.reason = "pinned slots"
