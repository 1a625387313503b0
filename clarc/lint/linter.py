"""Running the checks over a lint context, as the configuration and the comments say.

Which checks run on a file is decided in layers (see
:mod:`clarc.lint.selection`): the ``[tool.clarc.lint]`` table of the
nearest ``pyproject.toml`` above it (:mod:`clarc.lint.config`), then the
command line's ``--select`` / ``--ignore``. Then ``per-file-ignores``, the
file's disable comments (:mod:`clarc.lint.directives`) and the severity
overrides apply. Disable comments that name an unknown check, cannot be
read or turn nothing off are reported themselves (C901).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path

from clarc.lint.checks.base import Check
from clarc.lint.config import LintConfig, load_config
from clarc.lint.diagnostics import Diagnostic
from clarc.lint.checks.comments import DisableComment
from clarc.lint.directives import Directive, Malformed, parse
from clarc.lint.project import LintContext
from clarc.lint.selection import (KNOWN, enabled, find, is_known, matching, severity_of,
                                  specificity, unknown_message)

META = DisableComment.code


def selected(select: list[str] | None, ignore: list[str] | None) -> list[Check]:
    """The checks ``--select`` / ``--ignore`` leave (no configuration file)."""
    on = enabled([(select, ignore or [])])
    return [c for c in KNOWN if c.code in on]


@dataclass
class _FileDirectives:
    directives: list[Directive]
    malformed: list[Malformed]
    used: set[tuple[int, int]] = field(default_factory=set)  # (directive index, code column)


class Linter:
    """Lints as a project's configuration, the command line and its comments say.

    Args:
        select: ``--select`` (None: the configuration's choice).
        ignore: ``--ignore``.
        use_config: read ``[tool.clarc.lint]`` (False: the command line alone).
    """

    def __init__(self, select: list[str] | None = None, ignore: list[str] | None = None,
                 use_config: bool = True) -> None:
        self.cli = (select, list(ignore or []))
        self.use_config = use_config
        self._configs: dict[Path, LintConfig] = {}  # by folder
        self._enabled: dict[Path | None, frozenset[str]] = {}  # by pyproject.toml
        self._comments: dict[Path, _FileDirectives] = {}

    # --------------------------------------------------------- settings --

    def config_for(self, file: str | Path) -> LintConfig:
        """The settings that apply to ``file``: its project's, found once per folder."""
        if not self.use_config:
            return LintConfig()
        folder = Path(file).resolve()
        if folder.is_file() or not folder.exists():
            folder = folder.parent
        if folder not in self._configs:
            self._configs[folder] = load_config(folder)
        return self._configs[folder]

    def enabled_for(self, file: str | Path) -> frozenset[str]:
        """The codes of the checks that run on ``file`` (before its per-file ignores)."""
        config = self.config_for(file)
        if config.source not in self._enabled:
            self._enabled[config.source] = enabled([(config.select, config.ignore), self.cli])
        return self._enabled[config.source]

    def active(self, file: str | Path, code: str) -> bool:
        """Whether check ``code`` reports on ``file``: enabled and not ignored for its path."""
        if code not in self.enabled_for(file):
            return False
        ignored = self.config_for(file).ignored_here(file)
        return not ignored or code not in matching(ignored)

    def checks(self, files: list[Path]) -> list[Check]:
        """The checks to run: those enabled for some of the files."""
        on: set[str] = set()
        for f in files or [Path.cwd()]:
            on |= self.enabled_for(f)
        return [c for c in KNOWN if c.code in on]

    # -------------------------------------------------------------- run --

    def run(self, ctx: LintContext, checks: list[Check] | None = None) -> list[Diagnostic]:
        """The problems of the context's files, filtered, suppressed and re-graded."""
        todo = self.checks(ctx.files) if checks is None else checks
        raw: set[Diagnostic] = set()
        for check in todo:
            if check.scope == "project":
                raw.update(check.check_project(ctx))
            else:
                for gf in ctx.grammars:
                    raw.update(check.check_grammar(ctx, gf))
        ran = {c.code for c in todo}
        kept = [d for d in sorted(raw) if self.active(d.file, d.code) and not self._suppressed(d)]
        if META in ran:
            # Whether a check found nothing is only known for the checks of one file,
            # and only when the ontology checks could run.
            local = {c.code for c in todo if c.scope == "grammar"} if ctx.ontology is not None else set()
            kept += [d for d in self._comment_problems(ctx.files, local, unloaded(ctx))
                     if self.active(d.file, d.code) and not self._suppressed(d, count=False)]
        return sorted(self._graded(d) for d in kept)

    def _graded(self, d: Diagnostic) -> Diagnostic:
        level = severity_of(d.code, self.config_for(d.file).severity)
        return replace(d, severity=level) if level and level != d.severity else d

    # --------------------------------------------------------- comments --

    def _comments_of(self, file: str | Path) -> _FileDirectives:
        key = Path(file).resolve()
        if key not in self._comments:
            try:
                text = key.read_text(encoding="utf-8")
            except (OSError, UnicodeDecodeError):
                text = ""
            self._comments[key] = _FileDirectives(*parse(text))
        return self._comments[key]

    def _suppressed(self, d: Diagnostic, count: bool = True) -> bool:
        comments = self._comments_of(d.file)
        check = find(d.code)
        hit = False
        for i, directive in enumerate(comments.directives):
            if not directive.covers(d.line):
                continue
            if directive.codes is None:
                hit = True
                continue
            for selector, column in directive.codes:
                if check is not None and specificity(selector, check):
                    hit = True
                    if count:
                        comments.used.add((i, column))
        return hit

    def _comment_problems(self, files: list[Path], ran: set[str],
                          unloaded: set[Path]) -> list[Diagnostic]:
        """C901: unknown checks in disable comments, unreadable ones, and
        ``# clarc:`` comments that turned off a check of ``ran`` that found nothing there
        (not judged in the ``unloaded`` files: their checks did not see all of them)."""
        out: list[Diagnostic] = []
        meta = find(META)
        severity = meta.severity if meta is not None else "warning"
        for f in files:
            if not f.is_file():
                continue
            comments = self._comments_of(f)
            file = str(f)
            for bad in comments.malformed:
                out.append(Diagnostic(file, bad.line, bad.column, severity, META, bad.message, bad.hint))
            for i, directive in enumerate(comments.directives):
                for selector, column in directive.codes or ():
                    if not is_known(selector):
                        out.append(Diagnostic(file, directive.line, column, severity, META,
                                              f"'# {directive.form}' names {unknown_message(selector)}",
                                              "see clarc lint --list for the codes and names"))
                        continue
                    codes = matching([selector]) - {META}
                    if (i, column) in comments.used or not codes or directive.form == "noqa" \
                            or f.resolve() in unloaded:
                        continue
                    if any(c in ran and self.active(f, c) for c in codes):
                        where = {"line": "on this line", "next-line": "on the next line",
                                 "file": "in this file"}[directive.kind]
                        hint = ("a disable comment on a line of its own covers only that line: "
                                "use # clarc: disable-next-line=..." if directive.kind == "line"
                                and directive.alone else "remove the code (or the comment)")
                        out.append(Diagnostic(file, directive.line, column, severity, META,
                                              f"{selector} reports nothing {where}: "
                                              "the disable comment is stale",
                                              hint))
        return out


def unloaded(ctx: LintContext) -> set[Path]:
    """The files that did not load, or not whole (C001, C002 and the file errors C501-C503):
    the checks did not look at all of them, so a check finding nothing there says nothing."""
    errors = [e for gf in ctx.grammars for e in gf.errors
              if getattr(e, "code", "schema") in ("yaml-syntax", "schema")]
    errors += [*ctx.test_errors, *ctx.other_errors]
    errors += [s.error for s in ctx.snapshots if s.error is not None]
    errors += [g.error for rt in ctx.rule_tests for g in rt.givens if g is not None and g.error is not None]
    out = {Path(e.file).resolve() for e in errors if getattr(e, "file", None)}
    out |= {gf.path.resolve() for gf in ctx.grammars if gf.grammar is None and gf.tests is None}
    if ctx.ontology_error is not None and getattr(ctx.ontology_error, "file", None):
        out.add(Path(ctx.ontology_error.file).resolve())
    return out


def lint(ctx: LintContext, checks: list[Check] | None = None,
         linter: Linter | None = None) -> list[Diagnostic]:
    """The problems of ``ctx``: ``checks`` (default: as configured), with the
    files' disable comments, ``per-file-ignores`` and severity overrides applied."""
    return (linter or Linter()).run(ctx, checks)
