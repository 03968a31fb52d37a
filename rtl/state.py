"""The state of a machine's RTL as an upset reaches it (report Section V.4.1: what "an error"
in a machine does): every register of flip-flops and every writable memory of the Amaranth
design, by the names the design gives them, read from the design itself.

``targets(machine)`` (an :class:`alpha69.rtl.Machine`) is the one list: each register a
``Target`` named by its module path (the ``m.submodules`` names) and its signal's name
(``arith.acc.accumulator``), each memory by its module path (``scratchpad.storage``). A register
is a signal some statement of a clocked domain assigns; a memory is a ``Memory`` with a write
port, less the machine's read-only memories and registers (``machine.extra["read_only"]``: the
WNC's program ROM, the DDA's program, constant and D/A-map memories, mask-programmed in
operation: their load port writes only while the machine is held before start). Every name
must be a real one: a register the RTL leaves unnamed (``$signal``) or two of one name in one
module are refused here, not numbered. The DDA's MOS shift registers are registers here
(``y_memory.bits``: 960 flip-flops); ``rtl.upset_names`` names their bits as words.

``objects(fragment, machine)`` gives the same names' Amaranth objects in an elaborated design
(the simulator's testbench flips them); ``verilator_config(machine, text)`` the Verilator
configuration that makes exactly these variables of the exported Verilog writable from the
harness (``public_flat_rw``: Verilator re-evaluates the logic that reads them at every
evaluation, which is what a write between two clock edges needs), and ``verilator_names`` the
(scope, variable) of each target there. The exported Verilog renames a few registers (a port
that only copies a register takes its name: ``sequencer.ended_r`` is ``ended`` there), which
``verilator_names`` follows through the Verilog's ``assign`` lines.

Amaranth 0.5 has no public interface for a design's registers: this module reads
``Fragment.statements`` and ``_lhs_signals()`` (Amaranth is pinned, ``pyproject.toml``).
"""

from __future__ import annotations

import functools
import re
from dataclasses import dataclass

from amaranth.hdl import Fragment, MemoryData, MemoryInstance, Shape, Signal

from alpha69.rtl import Machine

__all__ = ["Target", "targets", "objects", "elaborate", "verilator_names", "verilator_config"]


@dataclass(frozen=True)
class Target:
    """One register (``kind`` "ff": ``width`` flip-flops) or memory (``kind`` "mem": ``words``
    words of ``width`` bits) of a machine's RTL."""
    name: str
    kind: str
    width: int
    words: int = 1

    @property
    def bits(self) -> int:
        return self.width * self.words


def elaborate(machine: Machine, **options) -> Fragment:
    """The machine's top component elaborated once: a simulator run on this fragment has the
    very signals ``objects`` names."""
    return Fragment.get(machine.top(**options), None)


def _walk(fragment: Fragment, path: tuple[str, ...] = ()):
    yield path, fragment
    for sub, name, _ in fragment.subfragments:
        yield from _walk(sub, path + (name,))


def _registers(fragment: Fragment) -> list[Signal]:
    seen: dict[int, Signal] = {}
    for domain, statements in fragment.statements.items():
        if domain == "comb":
            continue
        for stmt in statements:
            for sig in stmt._lhs_signals():
                seen.setdefault(id(sig), sig)
    return list(seen.values())


def objects(fragment: Fragment, machine: Machine) -> dict[str, tuple[Target, object]]:
    """Target name -> (the Target, its Amaranth Signal or MemoryData) in ``fragment``."""
    read_only = set(machine.extra.get("read_only", ()))
    out: dict[str, tuple[Target, object]] = {}
    for path, frag in _walk(fragment):
        where = ".".join(path)
        if isinstance(frag, MemoryInstance):
            data: MemoryData = frag._data
            if frag._write_ports and where not in read_only:
                width = Shape.cast(data.shape).width
                out[where] = (Target(where, "mem", width, data.depth), data)
            continue
        for sig in _registers(frag):
            name = f"{where}.{sig.name}" if where else sig.name
            if "$" in sig.name or name in out:
                raise ValueError(f"the {machine.name.upper()} RTL has a register without a "
                                 f"name of its own ({name}): name it in the RTL")
            if name not in read_only:
                out[name] = (Target(name, "ff", len(sig)), sig)
    return out


@functools.lru_cache(maxsize=None)
def targets(machine: Machine) -> tuple[Target, ...]:
    """Every register and writable memory of ``machine``'s RTL, in the design's order."""
    return tuple(t for t, _ in objects(elaborate(machine), machine).values())


# --- the exported Verilog (rtl.export.verilog_text) and Verilator ---------------------------

_MODULE = re.compile(r"^module \\?([^\s(]+) ?\((.*?)^endmodule", re.M | re.S)
# an escaped name (``\bit``) ends at a space: ``reg [4:0] \bit  = 5'h00;``
_REG = re.compile(r"^\s*reg (?:\[\d+:\d+\] )?\\?(\S+?)\s*(=|\[|;)", re.M)
_ASSIGN = re.compile(r"^\s*assign \\?(\S+?)\s*= \\?([\w$]+)\s*;", re.M)
_SUFFIX = re.compile(r"\$\d+$")


def _modules(text: str) -> dict[str, tuple[str, str]]:
    """Module path as the design names it (``arith.mq``) -> (Verilog module name, its body).
    Amaranth names a module after its instance path, numbering a name it had to make unique
    (``top.arith.mq$53``): the number is dropped here, as the gate flow drops it."""
    out = {}
    for m in _MODULE.finditer(text):
        verilog_name = m.group(1)
        path = ".".join(_SUFFIX.sub("", p) for p in verilog_name.split(".")[1:])
        out[path] = (verilog_name, m.group(2))
    return out


def clocked_variables(text: str) -> set[tuple[str, str]]:
    """(module, variable) of every register and memory the Verilog assigns at a clock edge
    (``<=``): what ``verilator_names`` must cover, less the read-only memories."""
    out = set()
    for verilog_name, body in (v for v in _modules(text).values()):
        regs = {m.group(1) for m in _REG.finditer(body)}
        for name in regs:
            if re.search(rf"^\s*\\?{re.escape(name)}\s*(\[.*\])?\s*<=", body, re.M):
                out.add((verilog_name, name))
    return out


def verilator_names(machine: Machine, text: str) -> dict[str, tuple[str, str]]:
    """Target name -> (Verilator scope, variable) in ``text``, the machine's exported Verilog."""
    mods = _modules(text)
    out = {}
    for t in targets(machine):
        path, _, var = t.name.rpartition(".")
        if path not in mods:
            raise ValueError(f"no module {path!r} in the exported Verilog of {machine.name}")
        verilog_name, body = mods[path]
        regs = {m.group(1) for m in _REG.finditer(body)}
        if var not in regs:
            alias = {m.group(1): m.group(2) for m in _ASSIGN.finditer(body)}.get(var)
            if alias not in regs:
                raise ValueError(f"register {t.name} is not in the exported Verilog")
            var = alias
        out[t.name] = (verilog_name, var)
    return out


def verilator_config(machine: Machine, text: str) -> str:
    """A Verilator configuration file (``.vlt``) making every target of ``text`` writable."""
    lines = ["`verilator_config",
             f"// alpha69: the {machine.name.upper()}'s registers and memories an upset flips "
             "(rtl/state.py)"]
    for scope, var in verilator_names(machine, text).values():
        lines.append(f'public_flat_rw -module "{scope}" -var "{var}"')
    return "\n".join(lines) + "\n"
