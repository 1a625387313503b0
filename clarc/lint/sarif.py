"""SARIF 2.1.0, the format code-scanning services read (``clarc lint --format sarif``).

One run whose tool is clarc: ``tool.driver.rules`` holds every check (its
code, name, summary, documentation with the passing and failing examples,
and default level), each result points to its rule (``ruleId`` and
``ruleIndex``) and to ``file:line:col`` as a URI relative to the source root
(``uriBaseId`` ``%SRCROOT%``, whose absolute URI is in the run's
``originalUriBaseIds``), so a GitHub code-scanning upload places it on the
line. A file outside the root gets an absolute ``file://`` URI.
"""

from __future__ import annotations

import importlib.metadata
import json
import re
from pathlib import Path
from typing import Any, Iterable, Sequence
from urllib.parse import quote

from clarc import __version__
from clarc.lint.checks.base import Check
from clarc.lint.diagnostics import Diagnostic
from clarc.lint.selection import KNOWN

SCHEMA = "https://json.schemastore.org/sarif-2.1.0.json"
VERSION = "2.1.0"
SRCROOT = "%SRCROOT%"
_URL_KEYS = ("homepage", "documentation", "repository", "source")


def source_root(start: str | Path) -> Path:
    """The root results are relative to: the nearest folder at or above
    ``start`` holding ``.git`` (the checkout a code-scanning service knows), or ``start``."""
    here = Path(start).resolve()
    for folder in (here, *here.parents):
        if (folder / ".git").exists():
            return folder
    return here


def information_uri() -> str | None:
    """clarc's web page, as its package metadata declares it (``[project.urls]``)."""
    try:
        meta = importlib.metadata.metadata("clarc")
    except importlib.metadata.PackageNotFoundError:
        return None
    urls = {}
    for entry in meta.get_all("Project-URL") or []:
        label, _, url = entry.partition(",")
        urls[label.strip().lower()] = url.strip()
    for key in _URL_KEYS:
        if urls.get(key, "").startswith(("https://", "http://")):
            return urls[key]
    home = meta.get("Home-page") or ""
    return home if home.startswith(("https://", "http://")) else None


def _level(severity: str) -> str:
    return {"error": "error", "warning": "warning"}.get(severity, "note")


def markdown(doc: str) -> str:
    """A check's reStructuredText-ish docstring as Markdown: ``x`` -> `x`,
    and the indented block after ``Passing::`` as a fenced YAML block."""
    out: list[str] = []
    fenced = False

    def close() -> None:
        while out and not out[-1].strip():
            out.pop()
        out.extend(["```", ""])

    for line in doc.splitlines():
        if fenced and line.strip() and not line.startswith((" ", "\t")):
            close()
            fenced = False
        if fenced:
            if line.strip() or out[-1] != "```yaml":  # no blank line opens the block
                out.append(line[4:] if line.startswith("    ") else line)
            continue
        line = re.sub(r"``(.+?)``", r"`\1`", line)
        if line.rstrip().endswith("::"):
            out.extend([line.rstrip()[:-1], "", "```yaml"])
            fenced = True
            continue
        out.append(line)
    if fenced:
        close()
    return "\n".join(out).rstrip("\n") + "\n"


def _description(check: Check) -> str:
    """The documentation before its examples."""
    paragraphs = []
    for p in check.doc().split("\n\n"):
        if p.rstrip().endswith("::"):
            break
        paragraphs.append(" ".join(p.split()))
    return "\n\n".join(paragraphs) or check.summary()


def rule(check: Check) -> dict[str, Any]:
    """A check as a SARIF ``reportingDescriptor``."""
    return {
        "id": check.code,
        "name": check.name,
        "shortDescription": {"text": check.summary()},
        "fullDescription": {"text": _description(check)},
        "help": {"text": check.doc(), "markdown": markdown(check.doc())},
        "defaultConfiguration": {"level": _level(check.severity)},
        "properties": {"tags": ["clarc", check.scope]},
    }


def artifact_location(file: str, root: Path) -> dict[str, Any]:
    """``{uri, uriBaseId}`` relative to ``root``, or an absolute ``file://`` URI."""
    path = Path(file).resolve()
    try:
        relative = path.relative_to(root)
    except ValueError:
        return {"uri": path.as_uri()}
    return {"uri": quote(relative.as_posix(), safe="/"), "uriBaseId": SRCROOT}


def sarif_log(diags: Iterable[Diagnostic], root: str | Path | None = None,
              checks: Sequence[Check] = KNOWN) -> dict[str, Any]:
    """The SARIF log of a lint run (``root``: what URIs are relative to,
    default :func:`source_root` of the current directory)."""
    base = Path(root).resolve() if root is not None else source_root(Path.cwd())
    index = {c.code: i for i, c in enumerate(checks)}
    driver: dict[str, Any] = {"name": "clarc", "version": __version__,
                              "semanticVersion": __version__}
    uri = information_uri()
    if uri:
        driver["informationUri"] = uri
    driver["rules"] = [rule(c) for c in checks]
    results = []
    for d in diags:
        result: dict[str, Any] = {
            "ruleId": d.code,
            "level": _level(d.severity),
            "message": {"text": d.message + (f"\nhint: {d.hint}" if d.hint else "")},
            "locations": [{"physicalLocation": {
                "artifactLocation": artifact_location(d.file, base),
                "region": {"startLine": max(1, d.line), "startColumn": max(1, d.column)},
            }}],
        }
        if d.code in index:
            result["ruleIndex"] = index[d.code]
        if d.hint:
            result["properties"] = {"hint": d.hint}
        results.append(result)
    return {
        "$schema": SCHEMA,
        "version": VERSION,
        "runs": [{
            "tool": {"driver": driver},
            "invocations": [{"executionSuccessful": True}],
            "originalUriBaseIds": {SRCROOT: {"uri": base.as_uri().rstrip("/") + "/"}},
            "columnKind": "unicodeCodePoints",
            "results": results,
        }],
    }


def format_sarif(diags: Iterable[Diagnostic], root: str | Path | None = None) -> str:
    """:func:`sarif_log` as indented JSON text."""
    return json.dumps(sarif_log(diags, root), indent=2, ensure_ascii=False) + "\n"
