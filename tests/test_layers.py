"""The dependency direction: the DSR imports nothing else of clarc; hal never imports clarc."""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def imported_modules(folder: Path) -> dict[Path, set[str]]:
    out = {}
    for f in folder.rglob("*.py"):
        names: set[str] = set()
        for node in ast.walk(ast.parse(f.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                names |= {a.name for a in node.names}
            elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                names.add(node.module)
        out[f] = names
    return out


def test_dsr_imports_nothing_else_of_clarc():
    for f, names in imported_modules(ROOT / "clarc" / "dsr").items():
        bad = {n for n in names if n.startswith("clarc") and not n.startswith("clarc.dsr")}
        assert not bad, f"{f.relative_to(ROOT)} imports {bad}"


def test_hal_never_imports_clarc():
    for f, names in imported_modules(ROOT / "hal").items():
        assert not {n for n in names if n.split(".")[0] == "clarc"}, f.relative_to(ROOT)


def function_level_imports(folder: Path) -> list[tuple[Path, int, str]]:
    """``(file, line, module)`` of each import of a clarc or hal module inside a function."""
    out = []
    for f in sorted(folder.rglob("*.py")):
        for fn in ast.walk(ast.parse(f.read_text(encoding="utf-8"))):
            if not isinstance(fn, (ast.FunctionDef, ast.AsyncFunctionDef)):
                continue
            for node in ast.walk(fn):
                names = [a.name for a in node.names] if isinstance(node, ast.Import) else \
                    [node.module or ""] if isinstance(node, ast.ImportFrom) and node.level == 0 else []
                out += [(f, node.lineno, n) for n in names if n.split(".")[0] in ("clarc", "hal")]
    return out


def test_no_import_inside_a_function_to_dodge_a_cycle():
    # The CLI's commands import their machinery when run, so that `clarc --help`
    # and `clarc lint` start without loading the session engine: start-up
    # time, not a cycle. Anywhere else an import inside a function is a cycle
    # in disguise.
    lazy_cli = {ROOT / "clarc" / "cli.py", *(ROOT / "clarc" / "commands").glob("*.py")}
    found = [(f.relative_to(ROOT), line, m) for folder in (ROOT / "clarc", ROOT / "hal")
             for f, line, m in function_level_imports(folder) if f not in lazy_cli]
    assert found == []
