"""The package's layers only point down (docs/architecture.md): the import graph of ``alpha69``
has no circle, no arrow up a layer, no arrow between two machines' folders of a layer; nothing
below the command line imports it or argparse; every import inside a function says why it is
deferred; no module above 400 lines; and the packaging lists every package."""

from __future__ import annotations

import ast
import re
import tomllib
from pathlib import Path

import pytest

from alpha69.sim.machines import NAMES

ROOT = Path(__file__).resolve().parents[1]
MAX_LINES = 400

# (layer, module prefixes), lowest first; a module may import its own layer and those below
LAYERS = [
    (0, ("alpha69", "alpha69.errors", "alpha69.files", "alpha69.progress", "alpha69.buildcache",
         "alpha69.plots", "alpha69.readers", "alpha69.sim")),
    (1, ("alpha69.isa", "alpha69.sim.world")),
    (2, ("alpha69.rtl", "alpha69.asm")),
    (3, ("alpha69.firmware",)),
    (4, ("alpha69.sim.engines",)),
    (5, ("alpha69.sim.loop",)),
    (6, ("alpha69.sim.machines",)),
    (7, ("alpha69.sim.studies", "alpha69.sim.session", "alpha69.sim.debug",
         "alpha69.sim.panel")),
    (8, ("alpha69.cli", "alpha69.__main__")),
]
# what a layer may not import although it is below it: the world knows no machine
FORBIDDEN = {"alpha69.sim.world": ("alpha69.isa", "alpha69.rtl", "alpha69.asm",
                                   "alpha69.firmware", "alpha69.sim.engines"),
             "alpha69.rtl": ("alpha69.asm",), "alpha69.asm": ("alpha69.rtl",),
             "alpha69.sim.loop": ("alpha69.sim.engines", "alpha69.rtl", "alpha69.asm")}
MACHINE_FOLDERS = ("alpha69.isa", "alpha69.asm", "alpha69.rtl", "alpha69.firmware",
                   "alpha69.sim.engines", "alpha69.sim.machines")
MACHINES = NAMES


def _modules() -> dict[str, Path]:
    out = {}
    for p in ROOT.rglob("*.py"):
        rel = p.relative_to(ROOT)
        if rel.parts[0] in ("tests", "bench", "build", ".venv") or rel.parts[0].startswith("."):
            continue
        parts = ["alpha69", *rel.with_suffix("").parts]
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = p
    return out


MODULES = _modules()


def _imports(name: str, path: Path):
    """(line, imported module, inside a function?, the statement's source) of every import."""
    tree = ast.parse(path.read_text())
    is_pkg = path.name == "__init__.py"
    top = {id(n) for n in tree.body}
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = name.split(".") if is_pkg else name.split(".")[:-1]
                base = base[:len(base) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            targets = [f"{mod}.{a.name}" if f"{mod}.{a.name}" in MODULES else mod
                       for a in node.names]
        elif isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        else:
            continue
        for t in targets:
            yield node.lineno, t, id(node) not in top


def _layer(mod: str) -> tuple[int, str] | None:
    best = None
    for layer, prefixes in LAYERS:
        for p in prefixes:
            if (mod == p or mod.startswith(p + ".")) and (best is None or len(p) > len(best[1])):
                if p in ("alpha69", "alpha69.sim") and mod != p:
                    continue
                best = (layer, p)
    return best


def _graph():
    return {m: {t for _, t, _ in _imports(m, p) if t.startswith("alpha69")}
            for m, p in MODULES.items()}


def test_every_module_has_a_layer():
    assert [m for m in MODULES if _layer(m) is None] == []


def test_imports_only_point_down():
    bad = []
    for m, targets in _graph().items():
        lm, pm = _layer(m)
        for t in targets:
            lt = _layer(t)
            if lt is None:
                bad.append(f"{m} -> {t} (no such module)")
                continue
            if lt[0] > lm:
                bad.append(f"{m} (layer {lm}) -> {t} (layer {lt[0]})")
            for prefix, banned in FORBIDDEN.items():
                if (m == prefix or m.startswith(prefix + ".")) and any(
                        t == b or t.startswith(b + ".") for b in banned):
                    bad.append(f"{m} -> {t} (a {prefix} module may not)")
    assert bad == []


def test_machine_folders_do_not_import_each_other():
    bad = []
    for m, targets in _graph().items():
        for folder in MACHINE_FOLDERS:
            mine = next((k for k in MACHINES if m.startswith(f"{folder}.{k}")), None)
            if mine is None:
                continue
            for t in targets:
                for other in MACHINES:
                    if other != mine and t.startswith(f"{folder}.{other}"):
                        bad.append(f"{m} -> {t}")
    assert bad == []


def test_no_import_circle():
    graph = _graph()
    index, low, stack, on, circles = {}, {}, [], set(), []

    def visit(v):                      # Tarjan's strongly connected components
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in graph.get(v, ()):
            if w not in graph:
                continue
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                circles.append(sorted(comp))

    for v in graph:
        if v not in index:
            visit(v)
    assert circles == []


def test_only_the_command_line_imports_argparse_and_it():
    bad = []
    for m, p in MODULES.items():
        if m.startswith("alpha69.cli") or m == "alpha69.__main__":
            continue
        for line, t, _ in _imports(m, p):
            if t == "argparse" or t.startswith("alpha69.cli"):
                bad.append(f"{m}:{line} imports {t}")
    assert bad == []


def test_deferred_imports_say_why():
    """An import inside a function is there for an optional extra or for start-up time, and a
    comment on it (or just above it) says so with the word "deferred"."""
    bad = []
    for m, p in MODULES.items():
        lines = p.read_text().splitlines()
        for line, t, inner in _imports(m, p):
            if inner and not _says_deferred(lines, line - 1):
                bad.append(f"{p.relative_to(ROOT)}:{line} {t}")
    assert bad == []


def _says_deferred(lines: list[str], k: int) -> bool:
    """The import at line ``k`` (0-based), or the block of imports and comments it ends, has a
    comment with the word "deferred"."""
    while k >= 0:
        text = lines[k].strip()
        if "deferred" in text:
            return True
        if not (text.startswith(("#", "from ", "import ")) or text.endswith((",", ")"))):
            return False
        k -= 1
    return False


def test_no_private_names_imported_from_another_module():
    bad = []
    for m, p in MODULES.items():
        tree = ast.parse(p.read_text())
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and node.module:
                for a in node.names:
                    if a.name.startswith("_") and not a.name.startswith("__"):
                        bad.append(f"{m} imports {node.module}.{a.name}")
    assert bad == []


def test_no_module_above_400_lines():
    big = {str(p.relative_to(ROOT)): n for p in list(MODULES.values())
           + sorted((ROOT / "tests").glob("*.py")) + sorted((ROOT / "bench").glob("*.py"))
           if (n := len(p.read_text().splitlines())) > MAX_LINES}
    assert big == {}


def test_pyproject_lists_every_package():
    conf = tomllib.loads((ROOT / "pyproject.toml").read_text())
    listed = set(conf["tool"]["setuptools"]["packages"])
    have = {m for m, p in MODULES.items() if p.name == "__init__.py"}
    assert listed == have


@pytest.mark.parametrize("doc", sorted((ROOT / "docs").glob("*.md")) + [ROOT / "README.md"],
                         ids=lambda p: p.name)
def test_paths_in_the_docs_exist(doc):
    """Every repository path a document names (``sim/loop/run.py``, ``firmware/wnc/alpha.s``)
    is there: a file moved is a document changed."""
    text = doc.read_text()
    tops = ("isa", "asm", "rtl", "firmware", "sim", "cli", "tests", "bench", "docs")
    pat = re.compile(r"(?<![\w./-])((?:%s)/[\w./-]*\w)" % "|".join(tops))
    missing = sorted({m for m in pat.findall(text)
                      if not (ROOT / m).exists() and not any(c in m for c in "*<>")})
    assert missing == []
