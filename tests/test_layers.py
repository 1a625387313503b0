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
