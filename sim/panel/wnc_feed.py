"""The whole-number computer on the panel (report Section V.4, Figure 29): the alpha program fed
one A/D word set per 20 ms frame (as ``sim.machines.wnc.fly`` makes them), alpha read from its
D/A word at every frame end, and its front panel: the accumulator, M-Q register, index register,
program counter and sequencer phase as lamps, the ROM listing at the instruction in progress,
the scratchpad with the program's names and each word at its scale (the ``FS`` of its line in
``alpha.s``).
"""

from __future__ import annotations

import re

from alpha69.firmware.wnc.interface import from_words
from alpha69.isa.wnc.tables import BIT_TIMES, FRAME_CLOCKS, INDEX_ADDR, SCRATCH_WORDS, Phase
from alpha69.sim.panel.cores import Core, open_core
from alpha69.sim.panel.feed import Feed

__all__ = ["WNCFeed", "word_scales"]

_DECL = re.compile(r"^\s*\.(input|output|var|reg)\s+([A-Za-z_]\w*)")
_FS = re.compile(r"\bFS\s+(.*)$")
_NUMBER = re.compile(r"[0-9.]+\Z")
_UNIT = re.compile(r"[A-Za-z][\w/^]*\Z")
SCRATCHPAD = "scratchpad.storage"


def word_scales(image) -> dict[str, tuple[float, str]]:
    """Each declared scratchpad word's full scale and unit, from the ``FS ...`` at the end of its
    line in the source (``FS 8 g``, ``FS CZ_FS``, ``FS 8 WT_FS lb``): the factors are numbers and
    ``.equ`` symbols; the word after them, if it looks like one, is the unit."""
    sym = image.symbols
    out = {}
    for line in image.lines:
        decl, fs = _DECL.match(line.text), _FS.search(line.text)
        if not (decl and fs):
            continue
        factor, unit = 1.0, ""
        tokens = fs.group(1).split()
        for i, tok in enumerate(tokens):
            if _NUMBER.match(tok):
                factor *= float(tok)
            elif tok in sym and sym[tok].kind == "equ":
                factor *= float(sym[tok].value)
            else:
                unit = tok if i and _UNIT.match(tok) else ""
                break
        out[decl.group(2)] = (factor, unit)
    return out


def _signed(w: int) -> int:
    return w - 0x10000 if w & 0x8000 else w


class WNCFeed(Feed):
    layout = "registers"
    bits = 16

    def prepare(self) -> None:
        prog, n = self.program, self.n
        words = self.machine.flight.input_words(prog, self.flight.samples)
        self._scratch0 = prog.initial_scratchpad(words)
        # frame k's words land at the boundary that starts it (frame 0's: the power-up state)
        self._feeds = [(k * FRAME_CLOCKS, {addr: int(words[name][k])
                                          for name, (addr, _) in prog.inputs.items()})
                       for k in range(1, n)]
        self._readouts = [(k + 1) * FRAME_CLOCKS for k in range(n)]
        image = prog.image
        self._names = {INDEX_ADDR: "INDEX", **image.scratch_map}
        self._scales = word_scales(image)
        self._alpha = prog.outputs["ALPHA"]

    def open_core(self) -> Core:
        image = self.program.image
        return open_core(self.machine, self.engine, image.rom, self._feeds, self._readouts,
                         scratch=self._scratch0, image=image)

    def read_alpha(self, session) -> float:
        addr, fs = self._alpha
        read = getattr(session, "read", None)        # the RTL sessions read one word cheaply
        word = read(SCRATCHPAD, addr) if read is not None else session.read_word(addr)
        return float(from_words(word, fs))

    def read_state(self, session) -> dict:
        st = session.state()
        out = {self._names.get(i, f"mem:{i}"): w for i, w in enumerate(st["mem"])}
        out.update(A=st["a"], MQ=st["mq"])
        return out

    # --- upsets ------------------------------------------------------------------------------
    def upset_words(self) -> list[str]:
        """Every named scratchpad word of the program (in address order) and the registers."""
        names = list(dict.fromkeys(self._names[a] for a in sorted(self._names)))
        return names + list(self.machine.upsets.REGISTERS)

    def upset_text(self, word: str, bit: int) -> str:
        """At a frame boundary, the flip lands at the end of the frame's first word time: after
        the frame's A/D words are written (an input word flipped earlier would be overwritten),
        before any instruction reads a word; inside a frame, at once."""
        clock = self.core.clock
        if word in self.machine.upsets.REGISTERS:
            return f"reg:{word}:{clock}:{bit}"
        at = clock + BIT_TIMES - 1 if clock % FRAME_CLOCKS == 0 else max(clock - 1, 0)
        return f"mem:{SCRATCHPAD}:{word}:{at}:{bit}"

    # --- the page ----------------------------------------------------------------------------
    def program_view(self) -> dict:
        image = self.program.image
        rows, seen = [], set()
        for sl in image.lines:
            for i, a in enumerate(sl.addresses):
                if a in seen:
                    continue
                seen.add(a)
                w = image.words[a]
                code, _, comment = sl.text.partition(";")
                text = (f"{a:03o}  {image.rom[a]:04o}  {code.rstrip()}" if i == 0 else
                        f"{a:03o}  {image.rom[a]:04o}          ({w.role if w else 'word'})")
                rows.append({"addr": a, "text": text,
                             "src": comment.strip() if i == 0 else "",
                             "line": sl.loc.line})
        return {"layout": self.layout, "title": f"{self.machine.title} ({self.engine})",
                "rom": rows, "steps": [["sample", "20 ms frame"], *self.steps],
                "upset_words": self.upset_words(), "bits": self.bits}

    def _pc_instr(self, st) -> int:
        """The address of the instruction in progress (the next one at an instruction
        boundary): inside one, the PC has passed its word, and its address word if read."""
        if st.get("fetch_pc") is not None:
            return st["fetch_pc"]
        a = (st["pc"] - 1) % 256
        w = self.program.image.words[a]
        return (a - 1) % 256 if w is not None and w.role == "address-word" else a

    def panel(self) -> dict:
        st = self.core.s.state()
        mem = st["mem"]
        rec = self.recovery
        hit = set(rec.differs) if rec is not None and not rec.finished else set()
        scratch = []
        for addr in range(SCRATCH_WORDS):
            name = self._names.get(addr, "-")
            fs, unit = self._scales.get(name, (None, ""))
            scratch.append({"addr": addr, "name": name, "word": mem[addr],
                            "value": None if fs is None else _signed(mem[addr]) / 32768 * fs,
                            "unit": unit, "hit": name in hit})
        return {"layout": self.layout, "clock": st["clock"], "frame_clock": st["frame_clock"],
                "a": st["a"], "mq": st["mq"], "x": mem[INDEX_ADDR], "pc": st["pc"],
                "pc_instr": self._pc_instr(st), "phase": st["phase"],
                "phases": [p.name for p in Phase], "scratch": scratch,
                "retired": st.get("retired")}
