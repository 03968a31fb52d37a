"""The debugger's terminal (report Section V: either machine stepped at the keyboard): a prompt
with readline's line editing, a history kept between runs (``~/.alpha69_debug_history``, or
``$ALPHA69_DEBUG_HISTORY``) and tab completion of the commands and the program's names; or a
script of commands (``-x SCRIPT``), each echoed after the prompt, then the debugger ends.

``open_debugger(machine, path, engine)`` loads the program (``program.load_wnc``/``load_dda``)
into a session (``sim.session.open_session``) and makes the ``commands.Debugger``.
"""

from __future__ import annotations

import os
import sys

from alpha69.readers import read_text
from alpha69.sim.debug.commands import COMMANDS, Debugger
from alpha69.sim.debug.program import load_dda, load_wnc
from alpha69.sim.session import open_session

__all__ = ["open_debugger", "interact", "run_script", "PROMPT", "HISTORY"]

PROMPT = "(a69) "
HISTORY = os.path.join("~", ".alpha69_debug_history")
_WORDS = ("a", "mq", "e", "pc", "x", "watch", "overflow", "alarm", "da", "ad", "now")


def open_debugger(machine: str, path: str | None, engine: str, out=print,
                  progress=None) -> Debugger:
    """The program at ``path`` (None: the built-in alpha program) on ``engine``."""
    if machine == "wnc":
        info = load_wnc(path)
        s = open_session("wnc", engine, info.rom, None, info.image, progress=progress)
    else:
        info = load_dda(path)
        s = open_session("dda", engine, info.program, progress=progress)
        if info.patch is not None:          # the alpha patch: its reset point's A/D words
            # deferred: the alpha patch's flight module, only for the built-in patch
            from alpha69.sim.session.dda_alpha import reset_words
            s.feed(reset_words(info.patch), clock=0)
    return Debugger(s, info, out)


def run_script(dbg: Debugger, path: str) -> int:
    """Every line of ``path`` (``#`` lines are comments); 1 if a command failed, else 0."""
    for line in read_text(path, "debugger script").splitlines():
        if not line.strip() or line.strip().startswith("#"):
            continue
        dbg.out(PROMPT + line.strip())
        if not dbg.execute(line):
            break
    return 1 if dbg.errors else 0


def _completer(dbg: Debugger):
    names = sorted(set(a for n, al in COMMANDS.items() for a in (n, *al)))
    words = sorted(set(dbg.info.completions()) | set(_WORDS))

    def complete(text, state):
        # deferred: readline exists only where the terminal has it
        import readline
        first = not readline.get_line_buffer()[:readline.get_begidx()].strip()
        pool = names if first else words
        got = [w + " " for w in pool if w.startswith(text)]
        return got[state] if state < len(got) else None
    return complete


def interact(dbg: Debugger, stdin=None) -> int:
    """The prompt until ``quit`` or end of input."""
    stdin = stdin or sys.stdin
    history = None
    if stdin.isatty():
        try:
            # deferred: readline is optional (not on every platform)
            import readline
        except ImportError:
            readline = None
        if readline is not None:
            history = os.path.expanduser(os.environ.get("ALPHA69_DEBUG_HISTORY", HISTORY))
            try:
                readline.read_history_file(history)
            except OSError:
                pass
            readline.set_completer(_completer(dbg))
            readline.set_completer_delims(" \t")
            readline.parse_and_bind("tab: complete")
    dbg.out(dbg.where())
    try:
        while True:
            try:
                line = input(PROMPT) if stdin is sys.stdin else _read(stdin)
            except EOFError:
                dbg.out("")
                break
            except KeyboardInterrupt:
                dbg.out("")
                continue
            if not dbg.execute(line):
                break
    finally:
        if history is not None:
            try:
                readline.set_history_length(1000)
                readline.write_history_file(history)
            except OSError:
                pass
    return 0


def _read(stdin) -> str:
    sys.stdout.write(PROMPT)
    sys.stdout.flush()
    line = stdin.readline()
    if not line:
        raise EOFError
    return line
