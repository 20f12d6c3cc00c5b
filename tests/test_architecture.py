"""The package's arrows run one way. Parsed from the source (AST), not imported:

- the library (every module outside the applications) imports no application;
- the applications are ``wearer`` (the simulated person), ``study`` (the simulated study, on
  wearers) and ``realtime`` (the live loop; its hardware stand-in is a simulated wearer):
  ``wearer`` imports neither of the others, ``realtime`` does not import ``study``, ``study``
  does not import ``realtime``;
- ``goalassist.cli`` is the front door above them all: it imports the applications' command
  modules by the names in its ``COMMANDS`` and nothing else of theirs;
- no import cycle, counting imports inside functions (a lazy import is still an arrow).
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import goalassist

ROOT = Path(goalassist.__file__).parent
APPLICATIONS = ("wearer", "study", "realtime")
#: Which applications each application may import.
ALLOWED = {"wearer": set(), "study": {"wearer"}, "realtime": {"wearer"}}


def _modules() -> dict[str, Path]:
    out = {}
    for path in ROOT.rglob("*.py"):
        parts = list(path.relative_to(ROOT.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        out[".".join(parts)] = path
    return out


MODULES = _modules()
KNOWN = set(MODULES) | {"goalassist._core"}


def _imports(name: str, path: Path) -> set[str]:
    """The package modules `name` imports: ``from .x import y`` is an arrow to ``x`` and, when
    ``x.y`` is a module, to it; ``from . import y`` only to the submodule ``y`` if there is one."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    out = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            subs = {f"{target}.{a.name}" for a in node.names} & KNOWN
            out |= subs if node.module is None and len(subs) == len(node.names) else subs | {target}
        elif isinstance(node, ast.Import):
            out |= {a.name for a in node.names}
    return {m for m in out if m in KNOWN and m != name}


GRAPH = {name: _imports(name, path) for name, path in MODULES.items()}


def _application(module: str) -> str | None:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 and parts[1] in APPLICATIONS else None


def test_the_graph_sees_the_imports_it_should():
    # guards the parser itself: known arrows of each kind are found
    assert "goalassist.recordings" in GRAPH["goalassist.realtime.recorder"]
    assert "goalassist.wearer" in GRAPH["goalassist.study.protocol"]
    assert "goalassist.assist" in GRAPH["goalassist.study.pipeline"]
    assert "goalassist.streams" in GRAPH["goalassist.realtime.loop"]  # from .. import streams


@pytest.mark.parametrize("module", sorted(m for m in MODULES if _application(m) is None and m != "goalassist.cli"))
def test_the_library_imports_no_application(module):
    assert not {m for m in GRAPH[module] if _application(m)}, f"{module} imports an application"


@pytest.mark.parametrize("module", sorted(m for m in MODULES if _application(m)))
def test_applications_import_only_what_they_stand_on(module):
    own = _application(module)
    others = {_application(m) for m in GRAPH[module]} - {None, own}
    assert others <= ALLOWED[own], f"{module} imports {sorted(others - ALLOWED[own])}"


def test_the_front_door_reaches_applications_only_through_their_commands():
    from goalassist.cli import COMMANDS

    assert {_application(m) for m in COMMANDS} == {None, *APPLICATIONS}
    assert all(m in MODULES and m.endswith(".commands") for m in COMMANDS)
    assert not {m for m in GRAPH["goalassist.cli"] if _application(m)}


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components of more than one module (Tarjan)."""
    index, low, stack, on, out = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in graph.get(v, ()):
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
                out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def test_no_import_cycle():
    assert _cycles(GRAPH) == []


def test_the_cycle_finder_finds_a_cycle():
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]


def test_no_python_module_over_600_lines():
    long = {m: n for m, p in MODULES.items() if (n := len(p.read_text().splitlines())) > 600}
    assert not long
