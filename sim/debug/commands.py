"""The debugger's commands (report Section V: either machine, any engine with a session), with
the habits of gdb: ``break``, ``step``, ``stepi``/``clock``, ``cont``, ``watch``, ``print``,
``x``, ``set``, ``frame``, ``cycle``, ``upset``, ``disasm``, ``info``, ``delete``, ``help``,
``quit``. ``Debugger.execute(line)`` runs one line; bad input is one line (``error: ...``) and
the debugger carries on. The text of each command's help is its method's docstring.
"""

from __future__ import annotations

import shlex

from alpha69.errors import UserError, clip
from alpha69.sim.debug import views
from alpha69.sim.debug.program import number

__all__ = ["Debugger", "COMMANDS"]

# command -> method; aliases after the name
COMMANDS = {"break": ("b",), "delete": ("d",), "step": ("s", "next", "n"),
            "stepi": ("si", "clock"), "cont": ("c", "continue"), "frame": (), "cycle": (),
            "watch": ("w",), "print": ("p",), "x": (), "set": (), "upset": (),
            "disasm": ("l", "list"), "info": ("i", "regs"), "help": ("h", "?"),
            "quit": ("q", "exit")}
_ALIASES = {a: name for name, al in COMMANDS.items() for a in (name, *al)}


class Debugger:
    """A session (``sim.session``) and what is known of its program (``program.WNCProgram`` or
    ``DDAProgramInfo``); ``out(text)`` prints."""

    def __init__(self, session, info, out=print):
        self.s, self.info, self.out = session, info, out
        self.wnc = session.machine == "wnc"
        self.breaks: dict[int, str] = {}
        self.watch_names: list[tuple[str, str]] = []      # (session name, as the user wrote)
        self.errors = 0

    # --- one line ----------------------------------------------------------------------------
    def execute(self, line: str) -> bool:
        """Run one command line; False when it was ``quit``."""
        line = line.strip()
        if not line or line.startswith("#"):
            return True
        try:
            words = shlex.split(line)
        except ValueError as exc:
            return self._error(f"{exc}")
        name = _ALIASES.get(words[0].lower())
        if name is None:
            return self._error(f"unknown command {clip(words[0])!r} (help lists them)")
        try:
            return getattr(self, f"do_{name}")(words[1:]) is not False
        except UserError as exc:
            return self._error(exc.message)
        except (ValueError, IndexError) as exc:
            return self._error(str(exc).splitlines()[0])
        except KeyboardInterrupt:
            self.out(f"interrupted at clock {self.s.clock}")
            return True

    def _error(self, message: str) -> bool:
        self.errors += 1
        self.out(f"error: {message}")
        return True

    @staticmethod
    def _count(args, default: int = 1) -> int:
        if not args:
            return default
        n = number(args[0])
        if n is None or n < 1 or len(args) > 1:
            raise UserError(f"expected a count >= 1, not {clip(' '.join(args))!r}")
        return n

    def where(self) -> str:
        st = self.s.state()
        return views.wnc_where(self.info, st) if self.wnc else views.dda_where(self.info, st)

    def _report(self, stop) -> None:
        line = self.s.describe(stop)
        if stop.reason == "watch":
            line = line.replace(stop.watch, dict(self.watch_names).get(stop.watch, stop.watch))
        self.out(line)
        self.out(self.where())

    # --- running -----------------------------------------------------------------------------
    def do_step(self, args):
        """step [N]: N instructions (WNC) or units, word times of 20 clocks (DDA)."""
        self._report(self.s.step(self._count(args)))

    def do_stepi(self, args):
        """stepi [N]: N clocks (inside a word time too, on the RTL engines)."""
        self._report(self.s.clocks(self._count(args)))

    def do_cont(self, args):
        """cont [CLOCKS]: run until a breakpoint or a watch (at most CLOCKS clocks; without
        a breakpoint or watch, CLOCKS is needed: the machine never stops by itself)."""
        if not args and not self.breaks and not self.watch_names:
            raise UserError("no breakpoint or watch to stop at: the machine runs for ever "
                            "(give cont CLOCKS, or break/watch first)")
        self._report(self.s.cont(self._count(args) if args else None))

    def do_frame(self, args):
        """frame [N]: to the N-th next 20 ms boundary (the WNC's real-time interrupt), past
        the breakpoints (a watch stops it)."""
        self._report(self.s.frame(self._count(args)))

    def do_cycle(self, args):
        """cycle [N]: to the N-th next cycle boundary (DDA: 960 clocks; WNC: its frame), past
        the breakpoints."""
        self._report(self.s.cycle(self._count(args)))

    # --- breakpoints and watches -------------------------------------------------------------
    def do_break(self, args):
        """break ADDR|LABEL|UNIT: stop before the fetch at a ROM address or label (WNC), before
        a unit's word time (DDA); break alone lists them."""
        if not args:
            for where, text in sorted(self.breaks.items()):
                self.out(f"  {text} ({where})")
            self.out(f"{len(self.breaks)} breakpoint(s)")
            return
        if len(args) != 1:
            raise UserError("break takes one address, label or unit")
        where = self.info.address(args[0]) if self.wnc else self.info.unit(args[0])
        self.breaks[where] = args[0]
        self.s.set_breaks(self.breaks)
        what = self.info.instruction(where) if self.wnc else self.info.unit_name(where)
        self.out(f"breakpoint at {args[0]} ({where}): {what}")

    def do_watch(self, args):
        """watch WORD: stop when it changes. WNC: a, mq, e, pc, x, a scratchpad word's name or
        address. DDA: UNIT (its Y changed), UNIT > V or UNIT < V (its Y crosses V), UNIT
        overflow, da J, ad C, alarm. watch alone lists them."""
        if not args:
            for _, text in self.watch_names:
                self.out(f"  {text}")
            self.out(f"{len(self.watch_names)} watch(es)")
            return
        name = self._wnc_watch(args) if self.wnc else self._dda_watch(args)
        names = [n for n, _ in self.watch_names] + [name]
        self.s.set_watches(names)
        self.watch_names.append((name, " ".join(args)))
        self.out(f"watching {' '.join(args)}")

    def _wnc_watch(self, args) -> str:
        if len(args) != 1:
            raise UserError("watch takes one register or scratchpad word")
        w = args[0]
        if w.lower() in ("a", "mq", "e", "pc", "x"):
            return w.lower()
        return f"mem:{self.info.word(w)}"

    def _dda_watch(self, args) -> str:
        if args[0] in ("da", "ad", "inc") and len(args) == 2:
            return f"{args[0]}:{args[1]}"
        if args == ["alarm"]:
            return "alarm"
        u = self.info.unit(args[0])
        if len(args) == 1:
            return f"y:{u}"
        if args[1:] == ["overflow"]:
            return f"ovf:{u}"
        v = number(args[2]) if len(args) == 3 and args[1] in (">", "<", "=") else None
        if v is None:
            raise UserError("watch UNIT, UNIT > V, UNIT < V, UNIT overflow, da J, ad C or "
                            "alarm")
        return f"y:{u}={v}"

    def do_delete(self, args):
        """delete: every breakpoint and watch; delete ADDR|LABEL|UNIT: that breakpoint;
        delete watch: every watch."""
        if not args:
            self.breaks.clear()
            self.watch_names.clear()
        elif args == ["watch"]:
            self.watch_names.clear()
        else:
            where = self.info.address(args[0]) if self.wnc else self.info.unit(args[0])
            if where not in self.breaks:
                raise UserError(f"no breakpoint at {clip(args[0])!r}")
            del self.breaks[where]
        self.s.set_breaks(self.breaks)
        self.s.set_watches([n for n, _ in self.watch_names])
        self.out(f"{len(self.breaks)} breakpoint(s), {len(self.watch_names)} watch(es)")

    # --- looking and changing ----------------------------------------------------------------
    def do_print(self, args):
        """print NAME...: registers (a, mq, e, pc, x), scratchpad words by name or address
        (WNC); units by name or number, da J, ad C (DDA); in decimal, hex and the report's
        units."""
        if not args:
            raise UserError("print what? (a register, a word or a unit)")
        st = self.s.state()
        for w in args:
            self.out(self._wnc_print(st, w) if self.wnc else self._dda_print(st, w))

    def _wnc_print(self, st, w: str) -> str:
        reg = w.lower()
        if reg in ("a", "mq", "x"):
            return views.wnc_word(self.info, reg.upper(), st[reg], 0 if reg == "x" else None)
        if reg in ("e", "pc"):
            return views.wnc_word(self.info, reg.upper(), st[reg], width=8)
        if w.startswith("mem[") and w.endswith("]"):
            w = w[4:-1]
        if w in self.info.labels and w not in self.info.words:
            return self.info.rom_constant(w)
        a = self.info.word(w)
        label = self.info.word_names.get(a, f"mem[{a}]")
        return views.wnc_word(self.info, f"{label} [{a}]", st["mem"][a], a)

    def _dda_print(self, st, w: str) -> str:
        part, _, i = w.partition(":")
        if part in ("da", "ad", "w") and i:
            j = number(i)
            words = st[part]
            if j is None or not 0 <= j < len(words):
                raise UserError(f"{clip(w)!r}: {part}:0..{len(words) - 1}")
            return views.dda_word(self.info, w, words[j])
        u = self.info.unit(w)
        name = self.info.unit_name(u) or f"unit {u}"
        return (views.dda_word(self.info, name, st["y"][u])
                + f"\n  R = {st['r'][u]}  dz = {st['inc'][u]:+d}  cp = {st['cp'][u]}")

    def do_x(self, args):
        """x FROM [COUNT] or x FROM-TO: scratchpad words (WNC), units (DDA)."""
        if not args or len(args) > 2:
            raise UserError("x FROM [COUNT] or x FROM-TO")
        get = self.info.word if self.wnc else self.info.unit
        if "-" in args[0] and len(args) == 1:
            lo, hi = (get(p) for p in args[0].split("-", 1))
        else:
            lo = get(args[0])
            hi = lo + self._count(args[1:], 8) - 1
        last = 30 if self.wnc else self.info.params.units - 1
        if hi < lo or hi > last:
            raise UserError(f"range {lo}-{hi}: give FROM <= TO <= {last}")
        st = self.s.state()
        for a in range(lo, hi + 1):
            if self.wnc:
                label = self.info.word_names.get(a, "")
                self.out(views.wnc_word(self.info, f"{a:2d} {label:<8}", st["mem"][a], a))
            else:
                self.out(views.dda_unit_line(self.info, st, a))

    def do_set(self, args):
        """set NAME VALUE (or NAME=VALUE): a register (a, mq, e, pc, x) or scratchpad word
        (WNC; VALUE an integer, or a number with a point in the word's units), a unit's Y
        (DDA: UNIT VALUE, or y:U, r:U, ad:C, da:J)."""
        if len(args) == 1 and "=" in args[0]:
            args = args[0].split("=", 1)
        if len(args) != 2:
            raise UserError("set NAME VALUE")
        name, text = args
        if self.wnc:
            name, value = self._wnc_value(name, text)
        else:
            value = number(text)
            if value is None:
                raise UserError(f"{clip(text)!r} is not an integer")
            if ":" not in name:
                name = f"y:{self.info.unit(name)}"
        self.s.write(name, value)
        self.out(f"{args[0]} set")

    def _wnc_value(self, name: str, text: str) -> tuple[str, int]:
        reg = name.lower()
        if reg not in ("a", "mq", "e", "pc", "x"):
            a = self.info.word(name)
            reg = f"mem:{a}"
        value = number(text)
        if value is None:
            try:
                f = float(text)
            except ValueError:
                raise UserError(f"{clip(text)!r} is not a number") from None
            fs = self.info.scales.get(int(reg[4:])) if reg.startswith("mem:") else None
            value = int(round(f / (fs or 1.0) * 32768))
        if not -32768 <= value <= 0xFFFF:
            raise UserError(f"{value} does not fit a 16-bit word")
        return reg, value & 0xFFFF

    def do_upset(self, args):
        """upset SPEC: the --inject language (ff:NAME:CLOCK:BIT, mem:NAME:WORD:CLOCK:BIT, ...;
        CLOCK "now": right after the clock just run); made when the run reaches its clock."""
        if len(args) != 1:
            raise UserError("upset takes one specification (see alpha69 run --help)")
        u = self.s.upset(args[0])
        when = "made" if u.text in self.s.upsets_done else f"due at clock {u.clock}"
        self.out(f"upset {args[0]}: {when}")

    def do_disasm(self, args):
        """disasm [ADDR|LABEL|UNIT]: the code around the PC (or ADDR) with its source lines."""
        st = self.s.state()
        if self.wnc:
            at = self.info.address(args[0]) if args else (
                st["fetch_pc"] if st["fetch_pc"] is not None else st["pc"])
            for line in views.wnc_disasm(self.info, at):
                self.out(line)
        else:
            at = self.info.unit(args[0]) if args else st["unit"]
            for u in range(max(0, at - 3), min(self.info.params.units, at + 5)):
                self.out(views.dda_unit_line(self.info, st, u, u == at))

    def do_info(self, args):
        """info: the registers and where the machine is."""
        st = self.s.state()
        lines = (views.wnc_registers(self.info, st) if self.wnc
                 else views.dda_registers(self.info, st))
        for line in lines:
            self.out(line)

    def do_help(self, args):
        """help [COMMAND]: the commands, or one command's help."""
        if args:
            name = _ALIASES.get(args[0].lower())
            if name is None:
                raise UserError(f"no command {clip(args[0])!r}")
            self.out(" ".join(getattr(self, f"do_{name}").__doc__.split()))
            return
        for name, aliases in COMMANDS.items():
            usage, _, what = " ".join(getattr(self, f"do_{name}").__doc__.split()).partition(": ")
            what = what.split(";")[0].split(". ")[0]
            what = what if len(what) <= 52 else what[:49] + "..."
            alias = f" ({', '.join(aliases)})" if aliases else ""
            self.out(f"  {usage + alias:<36} {what}")

    def do_quit(self, args):
        """quit: leave the debugger."""
        return False
