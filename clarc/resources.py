"""Where the data a session needs is found: the package's own, or a project's.

The distribution ships everything a session reads: the protocols, the
agents' grammars (with their rule tests), the planning domain (``asp/``),
the ontology, the scenarios and the HAL profiles. In a checkout they are the
top-level folders of DESIGN.md's layout; ``clarc/data/`` links to them, and
building the wheel copies them into the package, so
:func:`importlib.resources.files` finds them wherever clarc is installed.

A user's project may override any of it in its ``pyproject.toml`` (the
nearest one with a ``[tool.clarc]`` table, looked up from the current
directory, as ruff finds its configuration)::

    [tool.clarc]
    ontology  = "rules/ontology.yaml"   # replaces the package's ontology
    protocols = "protocols"             # folders searched before the package's
    scenarios = "scenarios"
    grammars  = "grammars"              # an agent's grammar: the project's file if it has one
    asp       = "asp"                   # the planning programs: the project's folder replaces
                                        # the package's (a domain's programs go together)
    profiles  = "profiles"              # HAL profiles

Paths are relative to the ``pyproject.toml``. A folder that is named but
missing is an error (a typo would otherwise silently fall back to the
package's data).
"""

from __future__ import annotations

from dataclasses import dataclass
from importlib import resources as _ir
from pathlib import Path

from clarc.dsr.ontology import find_ontology, project_table
from clarc.errors import SourceError

FOLDERS = ("protocols", "scenarios", "grammars", "asp", "profiles")
"""The kinds of data a project may override, folder by folder."""


class ResourceError(SourceError):
    """A ``[tool.clarc]`` setting is wrong, or data the package should ship is missing."""


def package_dir(kind: str) -> Path:
    """The package's own folder of ``kind`` (``protocols``, ``grammars``, ...)."""
    # Resolved: in a checkout clarc/data/* are links, and messages should name
    # the file a user edits.
    if kind == "profiles":
        return Path(str(_ir.files("hal") / "profiles")).resolve()
    if kind == "ontology":
        return Path(str(_ir.files("clarc") / "data" / "rules" / "ontology.yaml")).resolve()
    return Path(str(_ir.files("clarc") / "data" / kind)).resolve()


@dataclass(frozen=True)
class Resources:
    """The folders searched for each kind of data, the project's first."""

    ontology: Path
    search: dict[str, tuple[Path, ...]]
    project: Path | None = None  # the pyproject.toml the overrides come from

    def folders(self, kind: str) -> tuple[Path, ...]:
        return self.search[kind]

    def find(self, kind: str, filename: str) -> Path | None:
        """The first ``filename`` among the folders of ``kind``, or ``None``."""
        for folder in self.search[kind]:
            candidate = folder / filename
            if candidate.is_file():
                return candidate
        return None

    def names(self, kind: str, suffix: str = ".yaml") -> list[str]:
        """The stems of the ``suffix`` files in every folder of ``kind``."""
        return sorted({p.stem for folder in self.search[kind] for p in folder.glob(f"*{suffix}")})

    def require(self, kind: str, filename: str) -> Path:
        """Like :meth:`find`, but a missing file is a :class:`ResourceError`."""
        found = self.find(kind, filename)
        if found is None:
            where = ", ".join(str(f) for f in self.search[kind])
            raise ResourceError(f"no {filename} in {where}", file=str(self.search[kind][0]),
                                hint=f"reinstall clarc, or add {filename} to the project's {kind} folder")
        return found


def load_resources(start: str | Path | None = None) -> Resources:
    """The data folders for a run started in ``start`` (default: the current directory).

    Raises:
        ResourceError: a ``[tool.clarc]`` entry is not a string, or names a
            missing file or folder.
    """
    search = {kind: (package_dir(kind),) for kind in FOLDERS}
    ontology = package_dir("ontology")
    found = project_table(Path(start) if start is not None else Path.cwd())
    if found is None:
        return Resources(ontology, search)
    pyproject, table = found
    root = pyproject.parent
    for key in ("ontology", *FOLDERS):
        value = table.get(key)
        if value is None:
            continue
        if not isinstance(value, str) or not value:
            raise ResourceError(f"[tool.clarc] {key} must be a path (a string)", file=str(pyproject),
                                hint=f'e.g. {key} = "{key if key != "ontology" else "rules/ontology.yaml"}"')
        path = (root / value).resolve()
        if key == "ontology":
            if not path.is_file():
                raise ResourceError(f"[tool.clarc] ontology {value!r}: no such file", file=str(pyproject),
                                    hint="fix the path, or remove the entry to use clarc's own ontology")
            ontology = path
        else:
            if not path.is_dir():
                raise ResourceError(f"[tool.clarc] {key} {value!r}: no such folder", file=str(pyproject),
                                    hint="fix the path, or remove the entry to use clarc's own")
            own = package_dir(key).resolve()
            search[key] = (path,) if path == own else (path, own)
    return Resources(ontology, search, pyproject)


def project_ontology(start: str | Path) -> Path | None:
    """The ontology lint, rule tests and ``clarc show`` check a file against: its
    project's ``[tool.clarc] ontology``, or clarc's own when the project names
    none (what its sessions use); None outside any ``[tool.clarc]`` project."""
    found = find_ontology(start)
    if found is not None:
        return found
    return package_dir("ontology") if project_table(start) is not None else None
