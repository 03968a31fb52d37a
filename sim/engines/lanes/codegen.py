"""C++ code generation for the lane-parallel gate engine: a machine's TTL netlist (report Sections
V.3, V.4; ``netlist.parse``) as straight-line bitwise code over lane words, one word per net,
one bit per copy of the machine.

``generate(design, points)`` returns the text of ``model.h``:

- ``struct Model``: the persisted nets ``v[]`` (inputs, DFF outputs, every net read outside
  the combinational pass), one ``W m<i>[depth][width]`` per memory array, one ``Ring<N>`` per
  MOS shift register, the fault masks ``fa[]``/``fo[]`` (and/or per injection point) and the
  clock holds ``hold[]`` of the DFFs whose clock pin is faulted, what each memory's writes
  changed lately (``mv[]``) and each read port's last read (``rc<i>_<k>``, ``cpp/lanes_rt.h``);
- ``comb(Model*)``: the combinational logic in topological order (cells, memory read ports,
  the shift registers' outputs), each net a local;
- ``edge(Model*)``: one rising clock edge: memory writes in source order, shift-register steps,
  then every DFF at once;
- ``P_<port>[]`` / ``N_<port>``: the slots of every top-level port, lsb first (harness use);
  ``DFF_Q[]``, ``MEM_*`` tables for the bit-flip faults and state reads.

``points``: the injection points compiled in (``sites.all_points`` for a generic build, a
batch's points for a specialised one, ``[]`` for a fault-free build); point ``j`` uses masks
``fa[j]``, ``fo[j]`` (``fa`` all ones and ``fo`` zero: no fault).
"""

from __future__ import annotations

from alpha69.sim.engines.lanes.netlist import CONST0, CONST1, Design

__all__ = ["generate", "EXPR"]

EXPR = {"INV": "~{A}", "NAND2": "~({A} & {B})", "NOR2": "~({A} | {B})", "AND2": "({A} & {B})",
        "NAND3": "~({A} & {B} & {C})", "NAND4": "~({A} & {B} & {C} & {D})",
        "AOI22": "~(({A} & {B}) | ({C} & {D}))", "XOR2": "({A} ^ {B})",
        "MUX2": "(({A} & ~{S}) | ({B} & {S}))"}


def _order(d: Design) -> list:
    """Combinational nodes (("gate", cell) / ("read", mem, port) / ("peek", shift)) in
    dependency order; the sources are constants, inputs, DFF outputs and shift-register
    outputs."""
    ready = {CONST0, CONST1} | {s for v in d.inputs.values() for s in v}
    ready |= {c.out for c in d.dffs}
    for sh in d.shifts:
        ready |= {s for s in [sh.dout] + sh.tail if s is not None}
    nodes = [("gate", c, list(c.ins.values()), [c.out]) for c in d.gates]
    for i, m in enumerate(d.memories):
        nodes += [("read", (i, p), p.addr, p.data) for p in m.reads]
    for i, sh in enumerate(d.shifts):
        if sh.peek:
            nodes.append(("peek", i, [sh.peek_en] + sh.peek_addr, [s for s in sh.peek if s is not None]))
    waiting = {}
    need = []
    for k, (_, _, ins, _) in enumerate(nodes):
        missing = {s for s in ins if s not in ready}
        need.append(len(missing))
        for s in missing:
            waiting.setdefault(s, []).append(k)
    order, queue = [], [k for k, n in enumerate(need) if n == 0]
    while queue:
        k = queue.pop()
        order.append(nodes[k])
        for s in nodes[k][3]:
            for j in waiting.pop(s, []):
                need[j] -= 1
                if need[j] == 0:
                    queue.append(j)
    if len(order) != len(nodes):
        raise ValueError("combinational loop in the netlist")
    return _cone_order(d, order)


def _cone_order(d: Design, order: list) -> list:
    """``order`` (a dependency order) rearranged as the post-order of a depth-first walk from
    the nets read outside the pass: each net computed shortly before its readers, so fewer
    lane words are live at once (measured: 15 % faster on the WNC, a few % on the DDA)."""
    producer = {s: k for k, node in enumerate(order) for s in node[3]}
    keep = _persisted(d)
    roots = sorted({producer[s] for s in keep if s in producer}) + list(range(len(order)))
    done, out = set(), []
    for root in roots:
        stack = [(root, False)]
        while stack:
            k, expanded = stack.pop()
            if expanded:
                out.append(order[k])
                continue
            if k in done:
                continue
            done.add(k)
            stack.append((k, True))
            for s in reversed(order[k][2]):
                j = producer.get(s)
                if j is not None and j not in done:
                    stack.append((j, False))
    return out


def _persisted(d: Design) -> set:
    """Nets read outside comb(): DFF inputs, memory write ports, shift-register inputs, top
    outputs."""
    keep = set()
    for c in d.dffs:
        keep.add(c.ins["D"])
    for m in d.memories:
        for p in m.writes:
            keep |= {p.en, *p.addr, *p.data}
    for sh in d.shifts:
        keep |= {s for s in (sh.din, sh.shift, sh.run, sh.rst) if s is not None}
    for slots in d.outputs.values():
        keep |= set(slots)
    return keep


def generate(d: Design, points: list) -> str:
    index = {pt: j for j, pt in enumerate(points)}
    stem = {pt[1]: j for pt, j in index.items() if pt[0] == "stem"}
    branch = {(pt[1], pt[2]): j for pt, j in index.items() if pt[0] == "pin"}
    holds = {pt[1]: j for pt, j in index.items() if pt[0] == "clk"}
    keep = _persisted(d)
    clk = d.inputs["clk"][0]
    assert all(c.ins["C"] == clk for c in d.dffs), "a DFF not clocked by clk"
    inj = lambda e, j: f"(({e}) & s->fa[{j}]) | s->fo[{j}]"
    name = lambda s: "Z" if s == CONST0 else "O" if s == CONST1 else f"n{s}"
    out = ["// generated by sim/engines/lanes/codegen.py: do not edit", '#include "lanes_rt.h"',
           f"enum {{ NSLOT = {d.nslots}, NPOINT = {max(1, len(points))}, "
           f"NDFF = {len(d.dffs)}, NMEM = {len(d.memories)}, NSHIFT = {len(d.shifts)} }};"]
    for p, slots in {**d.inputs, **d.outputs}.items():
        out.append(f"static const int P_{p}[] = {{{', '.join(map(str, slots))}}}; "
                   f"enum {{ N_{p} = {len(slots)} }};")
    out.append(f"static const int DFF_Q[] = {{{', '.join(str(c.out) for c in d.dffs)}}};")
    out.append(f"static const int DFF_SITE[] = {{{', '.join(str(c.site) for c in d.dffs)}}};")
    out.append("struct Model {\n  W v[NSLOT];\n  W fa[NPOINT], fo[NPOINT];")
    out.append(f"  W hold[{max(1, len(holds))}];")
    for i, m in enumerate(d.memories):
        out.append(f"  W m{i}[{m.depth}][{m.width}];   // {m.name}")
    for i, sh in enumerate(d.shifts):
        out.append(f"  Ring<{sh.length}> r{i};   // {sh.name}")
    out.append(f"  MemVer mv[{max(1, len(d.memories))}];   // what writes changed (read caches)")
    for i, m in enumerate(d.memories):
        for k, port in enumerate(m.reads):
            out.append(f"  ReadCache<{len(port.addr)}, {m.width}> rc{i}_{k};")
    out.append("};")
    out.append(f"static const int MEM_DEPTH[] = {{{', '.join(str(m.depth) for m in d.memories) or 0}}};")
    out.append(f"static const int MEM_WIDTH[] = {{{', '.join(str(m.width) for m in d.memories) or 0}}};")
    out.append("static W *mem_word(Model *s, int i, int w) {\n  switch (i) {")
    for i, m in enumerate(d.memories):
        out.append(f"  case {i}: return s->m{i}[w];")
    out.append("  }\n  return 0;\n}")
    out.append(f"static const int SHIFT_LEN[] = {{{', '.join(str(sh.length) for sh in d.shifts) or 0}}};")
    out.append("static void shift_flip(Model *s, int i, int b, const W &lanes) {\n  switch (i) {")
    for i, sh in enumerate(d.shifts):
        out.append(f"  case {i}: s->r{i}.flip(b, lanes); return;")
    out.append("  }\n  (void)s; (void)b; (void)lanes;\n}")
    out.append("static void model_clear(Model *s) {\n  memset(s, 0, sizeof *s);")
    out.append("  for (int j = 0; j < NPOINT; j++) s->fa[j] = wones();")
    out.append(f"  s->v[{CONST1}] = wones();")
    out.append(f"  for (int i = 0; i < {max(1, len(d.memories))}; i++) s->mv[i].ver = 1;")
    for i in range(len(d.shifts)):
        out.append(f"  s->r{i}.clear();")
    for i, m in enumerate(d.memories):
        for w, val in sorted(m.init.items()):
            for b in range(m.width):
                if val >> b & 1:
                    out.append(f"  s->m{i}[{w}][{b}] = wones();")
    out.append("}")
    # --- comb
    out.append("static void comb(Model *s) {\n  W *v = s->v;\n  const W Z = wzero(), O = wones();")
    out.append("  (void)Z; (void)O;")

    def src(s):
        if s in (CONST0, CONST1):
            return
        if s in stem:
            out.append(f"  v[{s}] = {inj(f'v[{s}]', stem[s])};")
        out.append(f"  const W n{s} = v[{s}];")

    for slots in d.inputs.values():
        for s in slots:
            src(s)
    for c in d.dffs:
        src(c.out)
    for i, sh in enumerate(d.shifts):
        for k, s in enumerate([sh.dout] + sh.tail):
            if s is None:
                continue
            bit = 0 if k == 0 else sh.length - sh.word + k - 1
            e = f"s->r{i}.bit({bit})"
            out.append(f"  const W n{s} = {inj(e, stem[s]) if s in stem else e};")
            if s in keep:
                out.append(f"  v[{s}] = n{s};")

    def emit(s, e):
        out.append(f"  const W n{s} = {inj(e, stem[s]) if s in stem else e};")
        if s in keep:
            out.append(f"  v[{s}] = n{s};")

    for kind, obj, ins, outs in _order(d):
        if kind == "gate":
            c = obj
            args = {}
            for p, s in c.ins.items():
                e = name(s)
                if (c.site, p) in branch:
                    e = f"({inj(e, branch[c.site, p])})"
                args[p] = e
            emit(c.out, EXPR[c.kind].format(**args))
        elif kind == "read":
            i, port = obj
            m = d.memories[i]
            k = next(j for j, p in enumerate(m.reads) if p is port)
            t = f"t{len(out)}"
            out.append(f"  const W *{t}; {{ const W a[] = {{{', '.join(map(name, port.addr))}}}; "
                       f"{t} = mem_read_cached<{len(port.addr)}, {m.width}, {m.depth}>(s->m{i}, "
                       f"s->mv[{i}], s->rc{i}_{k}, a); }}")
            for b, s in enumerate(port.data):
                emit(s, f"{t}[{b}]")
        else:
            sh = d.shifts[obj]
            t = f"t{len(out)}"
            out.append(f"  W {t}[{sh.word}]; {{ const W a[] = {{{', '.join(map(name, sh.peek_addr))}}}; "
                       f"s->r{obj}.peek<{len(sh.peek_addr)}, {sh.word}, {sh.words}>"
                       f"({name(sh.peek_en)}, a, {t}); }}")
            for b, s in enumerate(sh.peek):
                if s is not None:
                    emit(s, f"{t}[{b}]")
    out.append("}")
    # --- edge
    out.append("static void edge(Model *s) {\n  W *v = s->v;")
    for i, m in enumerate(d.memories):
        for port in m.writes:
            out.append(f"  {{ const W a[] = {{{', '.join(f'v[{x}]' for x in port.addr)}}}; "
                       f"const W dd[] = {{{', '.join(f'v[{x}]' for x in port.data)}}}; "
                       f"mem_write<{len(port.addr)}, {m.width}, {m.depth}>(s->m{i}, s->mv[{i}], v[{port.en}], "
                       "a, dd); }")
    for i, sh in enumerate(d.shifts):
        en = f"v[{sh.run}]" + (f" & v[{sh.shift}]" if sh.shift is not None else "")
        out.append(f"  s->r{i}.clock(v[{sh.rst}], {en}, v[{sh.din}]);")
    for k, c in enumerate(d.dffs):
        e = f"v[{c.ins['D']}]"
        if (c.site, "D") in branch:
            e = inj(e, branch[c.site, "D"])
        out.append(f"  const W q{k} = {e};")
    for k, c in enumerate(d.dffs):
        if c.site in holds:
            h = f"s->fo[{holds[c.site]}]"           # hold lanes: fo of a clock point
            out.append(f"  v[{c.out}] = (q{k} & ~{h}) | (v[{c.out}] & {h});")
        else:
            out.append(f"  v[{c.out}] = q{k};")
    out.append("}")
    return "\n".join(out) + "\n"
