"""The modules of clarc.dsr import one another without a circle, and never inside a function.

Read from the source with ``ast``: every import counts, at module level,
under ``if TYPE_CHECKING:`` or inside a function, so that a circle cannot
hide behind a late or type-only import.
"""

from __future__ import annotations

import ast
from pathlib import Path

import networkx as nx

ROOT = Path(__file__).resolve().parents[2]
DSR = ROOT / "clarc" / "dsr"
PACKAGE = "clarc.dsr"


def module_name(path: Path) -> str:
    rel = path.relative_to(ROOT).with_suffix("")
    parts = rel.parts[:-1] if rel.name == "__init__" else rel.parts
    return ".".join(parts)


MODULES = {module_name(p): p for p in sorted(DSR.rglob("*.py"))}


def imports(source: str, module: str, is_package: bool = False) -> list[str]:
    """Every module imported by ``source`` (the text of ``module``), wherever the import is."""
    out: list[str] = []
    package = module if is_package else module.rpartition(".")[0]
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            out += [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:  # relative: from . import x, from .x import y
                anchor = package.split(".")
                anchor = anchor[:len(anchor) - (node.level - 1)]
                base = ".".join(anchor + ([base] if base else []))
            for a in node.names:
                # "from clarc.dsr import graph" imports the submodule when there is one.
                sub = f"{base}.{a.name}"
                out.append(sub if sub in MODULES else base)
    return out


def import_graph() -> nx.DiGraph:
    g = nx.DiGraph()
    g.add_nodes_from(MODULES)
    for name, path in MODULES.items():
        for target in imports(path.read_text(encoding="utf-8"), name, path.name == "__init__.py"):
            if target in MODULES and target != name:
                g.add_edge(name, target)
    return g


def function_level_imports(source: str) -> list[tuple[int, str]]:
    """(line, module) of every import inside a function or lambda."""
    found = []
    for fn in ast.walk(ast.parse(source)):
        if isinstance(fn, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)):
            for node in ast.walk(fn):
                if isinstance(node, ast.Import):
                    found += [(node.lineno, a.name) for a in node.names]
                elif isinstance(node, ast.ImportFrom):
                    found.append((node.lineno, "." * node.level + (node.module or "")))
    return found


def test_the_import_graph_is_read_from_every_module() -> None:
    g = import_graph()
    assert {"clarc.dsr.graph", "clarc.dsr.invariants", "clarc.dsr.snapshot",
            "clarc.dsr.snapshot_codec", "clarc.dsr.kinematics", "clarc.dsr.view"} <= set(g)
    # A few edges the layering relies on, so that a broken reader cannot pass vacuously.
    assert g.has_edge("clarc.dsr.graph", "clarc.dsr.invariants")
    assert g.has_edge("clarc.dsr.graph", "clarc.dsr.kinematics")
    assert g.has_edge("clarc.dsr.snapshot", "clarc.dsr.graph")
    assert g.has_edge("clarc.dsr", "clarc.dsr.graph")


def test_no_import_circle_in_the_dsr() -> None:
    g = import_graph()
    cycles = list(nx.simple_cycles(g))
    assert not cycles, "import circles: " + "; ".join(" -> ".join(c + [c[0]]) for c in cycles)


def test_what_the_graph_uses_does_not_import_the_graph() -> None:
    # The graph imports these; they read it through clarc.dsr.view instead.
    g = import_graph()
    below = ["clarc.dsr.invariants", "clarc.dsr.kinematics", "clarc.dsr.snapshot_codec",
             "clarc.dsr.view"]
    for name in below:
        reached = nx.descendants(g, name)
        assert "clarc.dsr.graph" not in reached, f"{name} imports the graph"
        assert "clarc.dsr.snapshot" not in reached, f"{name} imports clarc.dsr.snapshot"


def test_no_function_level_import_of_clarc_in_the_dsr() -> None:
    bad = []
    for name, path in MODULES.items():
        for line, target in function_level_imports(path.read_text(encoding="utf-8")):
            if target.startswith("clarc") or target.startswith("."):
                bad.append(f"{path.relative_to(ROOT)}:{line}: {target}")
    assert not bad, "imports inside functions (a cycle dodged?): " + ", ".join(bad)


def test_the_reader_sees_imports_inside_functions_and_type_checking() -> None:
    # The checks above are only as good as the reader: show it what they look for.
    src = ("from typing import TYPE_CHECKING\n"
           "if TYPE_CHECKING:\n    from clarc.dsr.graph import DSRGraph\n"
           "from . import values\n"
           "def f():\n    from clarc.dsr import snapshot\n    import matplotlib\n")
    found = imports(src, "clarc.dsr.probe")
    assert {"clarc.dsr.graph", "clarc.dsr.values", "clarc.dsr.snapshot", "matplotlib"} <= set(found)
    assert function_level_imports(src) == [(6, "clarc.dsr"), (7, "matplotlib")]
