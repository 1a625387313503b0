"""`clarc lint --format sarif` is valid SARIF 2.1.0, and `--output` writes a report whole or not at all."""

from __future__ import annotations

import email.message
import errno
import json
import os
import re
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

from clarc.cli import main
from clarc.errors import UsageError
from clarc import files as output  # write_atomic lives in clarc.files
from clarc.lint import sarif
from clarc.lint.checks.base import Check
from clarc.lint.diagnostics import Diagnostic
from clarc.lint.selection import KNOWN
from tests.lint.test_config import GRAMMAR, configure, project  # noqa: F401  (a fixture)

# The SARIF 2.1.0 schema (sarif-schema-2.1.0.json), for the objects clarc writes:
# each definition's required properties (an inner tuple: one of them), and every
# property it allows (the schema's objects take no others).
SCHEMA: dict[str, tuple[tuple[Any, ...], set[str]]] = {
    "sarifLog": (("version", "runs"), {"$schema", "version", "runs", "inlineExternalProperties", "properties"}),
    "run": (("tool",), {
        "tool", "invocations", "conversion", "language", "versionControlProvenance", "originalUriBaseIds",
        "artifacts", "logicalLocations", "graphs", "results", "automationDetails", "runAggregates",
        "baselineGuid", "redactionTokens", "defaultEncoding", "defaultSourceLanguage", "newlineSequences",
        "columnKind", "externalPropertyFileReferences", "threadFlowLocations", "taxonomies", "addresses",
        "translations", "policies", "webRequests", "webResponses", "specialLocations", "properties"}),
    "tool": (("driver",), {"driver", "extensions", "properties"}),
    "toolComponent": (("name",), {
        "guid", "name", "organization", "product", "productSuite", "shortDescription", "fullDescription",
        "fullName", "version", "semanticVersion", "dottedQuadFileVersion", "releaseDateUtc", "downloadUri",
        "informationUri", "globalMessageStrings", "notifications", "rules", "taxa", "locations", "language",
        "contents", "isComprehensive", "localizedDataSemanticVersion",
        "minimumRequiredLocalizedDataSemanticVersion", "associatedComponent", "translationMetadata",
        "supportedTaxonomies", "properties"}),
    "reportingDescriptor": (("id",), {
        "id", "deprecatedIds", "guid", "deprecatedGuids", "name", "deprecatedNames", "shortDescription",
        "fullDescription", "messageStrings", "defaultConfiguration", "helpUri", "help", "relationships",
        "properties"}),
    "reportingConfiguration": ((), {"enabled", "level", "rank", "parameters", "properties"}),
    "multiformatMessageString": (("text",), {"text", "markdown", "properties"}),
    "invocation": (("executionSuccessful",), {
        "commandLine", "arguments", "responseFiles", "startTimeUtc", "endTimeUtc", "exitCode",
        "ruleConfigurationOverrides", "notificationConfigurationOverrides", "toolExecutionNotifications",
        "toolConfigurationNotifications", "exitCodeDescription", "exitSignalName", "exitSignalNumber",
        "processStartFailureMessage", "executionSuccessful", "machine", "account", "processId",
        "executableLocation", "workingDirectory", "environmentVariables", "stdin", "stdout", "stderr",
        "stdoutStderr", "properties"}),
    "result": (("message",), {
        "ruleId", "ruleIndex", "rule", "kind", "level", "message", "analysisTarget", "locations", "guid",
        "correlationGuid", "occurrenceCount", "partialFingerprints", "fingerprints", "stacks", "codeFlows",
        "graphs", "graphTraversals", "relatedLocations", "suppressions", "baselineState", "rank",
        "attachments", "hostedViewerUri", "workItemUris", "provenance", "fixes", "taxa", "webRequest",
        "webResponse", "properties"}),
    "message": ((("text", "id"),), {"text", "markdown", "id", "arguments", "properties"}),
    "location": ((), {"id", "physicalLocation", "logicalLocations", "message", "annotations", "relationships",
                      "properties"}),
    "physicalLocation": ((("address", "artifactLocation"),),
                         {"address", "artifactLocation", "region", "contextRegion", "properties"}),
    "artifactLocation": ((), {"uri", "uriBaseId", "index", "description", "properties"}),
    "region": ((), {"startLine", "startColumn", "endLine", "endColumn", "charOffset", "charLength",
                    "byteOffset", "byteLength", "snippet", "message", "sourceLanguage", "properties"}),
}
LEVELS = {"none", "note", "warning", "error"}
URI_REFERENCE = re.compile(r"^[A-Za-z0-9\-._~:/?#\[\]@!$&'()*+,;=%]+$")


def schema_errors(log: Any) -> list[str]:
    """What in ``log`` breaks the 2.1.0 schema's required fields, allowed properties and value rules."""
    errors: list[str] = []

    def obj(value: Any, kind: str, where: str) -> bool:
        if not isinstance(value, dict):
            errors.append(f"{where}: a {kind} must be an object")
            return False
        required, allowed = SCHEMA[kind]
        for r in required:
            if isinstance(r, tuple) and not any(k in value for k in r):
                errors.append(f"{where}: a {kind} needs one of {r}")
            elif isinstance(r, str) and r not in value:
                errors.append(f"{where}: a {kind} needs {r!r}")
        for k in value:
            if k not in allowed:
                errors.append(f"{where}: {k!r} is not a property of {kind}")
        return True

    def string(value: Any, where: str) -> None:
        if not isinstance(value, str):
            errors.append(f"{where}: must be a string")

    def mms(value: Any, where: str) -> None:
        if obj(value, "multiformatMessageString", where):
            string(value["text"], where + ".text")

    def artifact(value: Any, where: str) -> None:
        if obj(value, "artifactLocation", where) and "uri" in value:
            string(value["uri"], where + ".uri")
            if not URI_REFERENCE.match(value["uri"]):
                errors.append(f"{where}.uri: {value['uri']!r} is not a URI reference")

    if not obj(log, "sarifLog", "log"):
        return errors
    if log.get("version") != "2.1.0":
        errors.append("log.version must be '2.1.0'")
    if not isinstance(log.get("runs"), list):
        return errors + ["log.runs must be an array"]
    for i, run in enumerate(log["runs"]):
        w = f"runs[{i}]"
        if not obj(run, "run", w) or not obj(run.get("tool"), "tool", w + ".tool"):
            continue
        driver = run["tool"].get("driver")
        if not obj(driver, "toolComponent", w + ".tool.driver"):
            continue
        string(driver.get("name"), w + ".tool.driver.name")
        rules = driver.get("rules", [])
        ids = [r.get("id") for r in rules]
        if len(set(map(json.dumps, rules))) != len(rules):
            errors.append(f"{w}: rules must be unique")
        for j, rule in enumerate(rules):
            rw = f"{w}.tool.driver.rules[{j}]"
            if not obj(rule, "reportingDescriptor", rw):
                continue
            string(rule.get("id"), rw + ".id")
            for key in ("shortDescription", "fullDescription", "help"):
                if key in rule:
                    mms(rule[key], f"{rw}.{key}")
            if "defaultConfiguration" in rule and obj(rule["defaultConfiguration"], "reportingConfiguration",
                                                        rw + ".defaultConfiguration"):
                if rule["defaultConfiguration"].get("level", "warning") not in LEVELS:
                    errors.append(f"{rw}.defaultConfiguration.level is not one of {LEVELS}")
        for j, inv in enumerate(run.get("invocations", [])):
            if obj(inv, "invocation", f"{w}.invocations[{j}]") and not isinstance(inv.get("executionSuccessful"), bool):
                errors.append(f"{w}.invocations[{j}].executionSuccessful must be a boolean")
        for name, base in run.get("originalUriBaseIds", {}).items():
            artifact(base, f"{w}.originalUriBaseIds[{name}]")
            if not base.get("uri", "").endswith("/"):
                errors.append(f"{w}.originalUriBaseIds[{name}].uri must end with '/'")
        if run.get("columnKind", "unicodeCodePoints") not in ("utf16CodeUnits", "unicodeCodePoints"):
            errors.append(f"{w}.columnKind is not a column kind")
        for j, result in enumerate(run.get("results", [])):
            rw = f"{w}.results[{j}]"
            if not obj(result, "result", rw):
                continue
            if obj(result.get("message"), "message", rw + ".message") and "text" in result["message"]:
                string(result["message"]["text"], rw + ".message.text")
            if result.get("level", "warning") not in LEVELS:
                errors.append(f"{rw}.level is not one of {LEVELS}")
            index = result.get("ruleIndex", -1)
            if not isinstance(index, int) or index < -1 or index >= len(rules):
                errors.append(f"{rw}.ruleIndex {index!r} is not an index of the rules")
            elif index >= 0 and "ruleId" in result and ids[index] != result["ruleId"]:
                errors.append(f"{rw}: ruleIndex {index} is rule {ids[index]!r}, not {result['ruleId']!r}")
            for k, loc in enumerate(result.get("locations", [])):
                lw = f"{rw}.locations[{k}]"
                if not obj(loc, "location", lw) or "physicalLocation" not in loc:
                    continue
                phys = loc["physicalLocation"]
                if not obj(phys, "physicalLocation", lw + ".physicalLocation"):
                    continue
                if "artifactLocation" in phys:
                    artifact(phys["artifactLocation"], lw + ".physicalLocation.artifactLocation")
                    base = phys["artifactLocation"].get("uriBaseId")
                    if base is not None and base not in run.get("originalUriBaseIds", {}):
                        errors.append(f"{lw}: uriBaseId {base!r} is not in originalUriBaseIds")
                if "region" in phys and obj(phys["region"], "region", lw + ".physicalLocation.region"):
                    for key in ("startLine", "startColumn", "endLine", "endColumn"):
                        v = phys["region"].get(key, 1)
                        if not isinstance(v, int) or isinstance(v, bool) or v < 1:
                            errors.append(f"{lw}.physicalLocation.region.{key} must be an integer >= 1")
    return errors


def sarif_of(capsys, *args: str) -> tuple[int, dict[str, Any]]:
    status = main(["lint", "--format", "sarif", *args])
    return status, json.loads(capsys.readouterr().out)


def test_the_log_is_valid_sarif_2_1_0(project, capsys):
    configure(project, '[tool.clarc.lint]\nseverity = {C402 = "error"}\n')
    status, log = sarif_of(capsys, str(project / "grammars"))
    assert status == 1
    assert schema_errors(log) == []
    assert log["$schema"].endswith("sarif-2.1.0.json") and log["version"] == "2.1.0"
    run = log["runs"][0]
    driver = run["tool"]["driver"]
    assert driver["name"] == "clarc" and driver["version"]
    assert [r["id"] for r in driver["rules"]] == [c.code for c in KNOWN]
    for r, check in zip(driver["rules"], KNOWN):
        assert r["name"] == check.name and r["shortDescription"]["text"] == check.summary()
        assert r["defaultConfiguration"]["level"] == check.severity
        assert "Passing" in r["help"]["text"] and "```yaml" in r["help"]["markdown"]
        assert "Passing" not in r["fullDescription"]["text"]
    found = {(res["ruleId"], res["locations"][0]["physicalLocation"]["region"]["startLine"]): res
             for res in run["results"]}
    unused = found[("C102", 5)]
    assert unused["level"] == "warning"
    assert unused["locations"][0]["physicalLocation"] == {
        "artifactLocation": {"uri": "grammars/speech.yaml", "uriBaseId": "%SRCROOT%"},
        "region": {"startLine": 5, "startColumn": 83}}
    assert "$extra" in unused["message"]["text"] and "hint:" in unused["message"]["text"]
    assert found[("C402", 14)]["level"] == "error"  # the configured severity...
    assert driver["rules"][found[("C402", 14)]["ruleIndex"]]["defaultConfiguration"]["level"] == "warning"
    assert run["originalUriBaseIds"]["%SRCROOT%"]["uri"] == project.resolve().as_uri() + "/"


def test_help_markdown_fences_the_examples():
    class Doc(Check):
        """Summary with ``code``.

        More.

        Passing::

            a: 1

        Failing::

            a: 2      # bad
        """

    assert sarif.markdown(Doc.doc()) == ("Summary with `code`.\n\nMore.\n\nPassing:\n\n```yaml\na: 1\n```\n\n"
                                         "Failing:\n\n```yaml\na: 2      # bad\n```\n")
    assert sarif.rule(Doc())["fullDescription"] == {"text": "Summary with ``code``.\n\nMore."}


def test_the_validator_catches_what_the_schema_forbids(project, capsys):
    _, log = sarif_of(capsys, str(project / "grammars"))
    broken = json.loads(json.dumps(log))
    del broken["runs"][0]["tool"]["driver"]["name"]
    broken["runs"][0]["results"][0]["ruleIndex"] = 0
    broken["runs"][0]["results"][0]["locations"][0]["physicalLocation"]["region"]["startLine"] = 0
    broken["runs"][0]["results"][0]["level"] = "fatal"
    broken["runs"][0]["results"][1]["message"] = {"txt": "x"}
    broken["version"] = "2.1"
    errors = "\n".join(schema_errors(broken))
    for words in ("needs 'name'", "ruleIndex 0 is rule", "startLine must be", "level is not one",
                  "needs one of ('text', 'id')", "'txt' is not a property", "version must be"):
        assert words in errors


def test_uris_are_relative_to_the_checkout_and_escaped(tmp_path, capsys):
    (tmp_path / ".git").mkdir()
    sub = tmp_path / "robots" / "carer"
    (sub / "grammars").mkdir(parents=True)
    (sub / "pyproject.toml").write_text("[tool.clarc]\n")
    f = sub / "grammars" / "my speech é.yaml"
    f.write_text(GRAMMAR)
    _, log = sarif_of(capsys, str(f))
    assert schema_errors(log) == []
    uris = {r["locations"][0]["physicalLocation"]["artifactLocation"]["uri"] for r in log["runs"][0]["results"]}
    assert uris == {"robots/carer/grammars/my%20speech%20%C3%A9.yaml"}
    assert log["runs"][0]["originalUriBaseIds"]["%SRCROOT%"]["uri"] == tmp_path.resolve().as_uri() + "/"


def test_a_file_outside_the_root_gets_an_absolute_uri(tmp_path):
    outside = tmp_path / "elsewhere" / "g.yaml"
    log = sarif.sarif_log([Diagnostic(str(outside), 0, 0, "warning", "C102", "m")], root=tmp_path / "root")
    assert schema_errors(log) == []
    loc = log["runs"][0]["results"][0]["locations"][0]["physicalLocation"]
    assert loc["artifactLocation"] == {"uri": outside.resolve().as_uri()}
    assert loc["region"] == {"startLine": 1, "startColumn": 1}  # an unknown position is the file's start


def test_information_uri_comes_from_the_package_metadata(monkeypatch):
    meta = email.message.Message()
    meta["Name"] = "clarc"
    meta["Project-URL"] = "Bug Tracker, https://example.org/clarc/issues"
    meta["Project-URL"] = "Documentation, https://example.org/clarc/docs"
    monkeypatch.setattr(sarif.importlib.metadata, "metadata", lambda name: meta)
    assert sarif.information_uri() == "https://example.org/clarc/docs"
    driver = sarif.sarif_log([], root=Path.cwd())["runs"][0]["tool"]["driver"]
    assert driver["informationUri"] == "https://example.org/clarc/docs"
    monkeypatch.setattr(sarif.importlib.metadata, "metadata", lambda name: email.message.Message())
    assert "informationUri" not in sarif.sarif_log([], root=Path.cwd())["runs"][0]["tool"]["driver"]


# --------------------------------------------------------------- --output ---


@pytest.mark.parametrize("fmt", ["text", "json", "github", "sarif"])
def test_output_writes_the_report_to_a_file(project, capsys, fmt):
    g = str(project / "grammars")
    main(["lint", "--format", fmt, g])
    printed = capsys.readouterr().out
    target = project / f"report.{fmt}"
    status = main(["lint", "--format", fmt, "--output", str(target), g])
    assert status == 1 and capsys.readouterr().out == ""
    assert target.read_text(encoding="utf-8") == printed and printed
    umask = os.umask(0)
    os.umask(umask)
    assert target.stat().st_mode & 0o777 == 0o666 & ~umask
    assert sorted(p.name for p in project.iterdir() if p.name.startswith(".report")) == []


def test_output_into_a_missing_folder(project, capsys):
    target = project / "no" / "such" / "out.sarif"
    assert main(["lint", "--format", "sarif", "-o", str(target), str(project / "grammars")]) == 2
    out, err = capsys.readouterr()
    assert out == "" and f"cannot write {target}: there is no folder {target.parent}" in err
    assert not (project / "no").exists()


def test_output_onto_a_folder_or_under_a_file(project, capsys):
    assert main(["lint", "-o", str(project / "grammars"), str(project / "grammars")]) == 2
    assert "it is a folder" in capsys.readouterr().err
    assert main(["lint", "-o", str(project / "pyproject.toml" / "x"), str(project / "grammars")]) == 2
    assert "is not a folder" in capsys.readouterr().err


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders; the failed-write test below "
                                              "covers the same path")
def test_output_into_a_read_only_folder(project, capsys):
    folder = project / "ro"
    folder.mkdir()
    folder.chmod(0o555)
    try:
        assert main(["lint", "--format", "sarif", "-o", str(folder / "out.sarif"), str(project / "grammars")]) == 2
        assert "cannot write" in capsys.readouterr().err
        assert list(folder.iterdir()) == []
    finally:
        folder.chmod(0o755)


def test_a_failed_write_leaves_the_old_file_and_no_temporary(project, capsys, monkeypatch):
    target = project / "out.sarif"
    target.write_text("the previous report\n")

    def read_only(src: str, dst: str) -> None:
        raise OSError(errno.EROFS, os.strerror(errno.EROFS), dst)

    monkeypatch.setattr(output.os, "replace", read_only)
    assert main(["lint", "--format", "sarif", "-o", str(target), str(project / "grammars")]) == 2
    err = capsys.readouterr().err
    assert f"cannot write {target}: {os.strerror(errno.EROFS)}" in err and "Traceback" not in err
    assert target.read_text() == "the previous report\n"
    assert sorted(p.name for p in project.iterdir() if p.suffix == ".tmp") == []


def test_a_full_disk_midway_leaves_no_partial_file(tmp_path, monkeypatch):
    real_fdopen = os.fdopen

    class Full:
        def __init__(self, fd: int, *a: Any, **k: Any) -> None:
            self.f = real_fdopen(fd, *a, **k)

        def __enter__(self) -> "Full":
            return self

        def __exit__(self, *exc: Any) -> None:
            self.f.close()

        def write(self, text: str) -> int:
            self.f.write(text[: len(text) // 2])
            self.f.flush()
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(output.os, "fdopen", Full)
    with pytest.raises(UsageError) as e:
        output.write_atomic(tmp_path / "out.json", "x" * 1000)
    assert "cannot write" in str(e.value) and os.strerror(errno.ENOSPC) in str(e.value)
    assert list(tmp_path.iterdir()) == []


# ------------------------------------------------------ standard output ---


def test_a_dash_means_standard_output_and_an_empty_name_is_refused(project, capsys):
    g = str(project / "grammars")
    main(["lint", "--format", "json", g])
    printed = capsys.readouterr().out
    assert main(["lint", "--format", "json", "-o", "-", g]) == 1
    assert capsys.readouterr().out == printed and not (project / "-").exists()
    assert main(["lint", "-o", "", g]) == 2
    out, err = capsys.readouterr()
    assert out == "" and "--output names no file" in err


def test_a_closed_standard_output_is_a_usage_error_unless_there_is_an_output(project, capsys, monkeypatch):
    g = str(project / "grammars")
    monkeypatch.setattr("sys.stdout", None)  # started with it closed (>&-)
    assert main(["lint", g]) == 2
    err = capsys.readouterr().err
    assert "standard output is closed" in err and "--output FILE" in err and "internal error" not in err
    assert main(["lint", "--format", "sarif", "-o", str(project / "out.sarif"), g]) == 1
    assert json.loads((project / "out.sarif").read_text())["version"] == "2.1.0"


def test_a_standard_output_not_open_for_writing_is_a_usage_error(project, capsys, monkeypatch):
    class ReadOnly:
        def write(self, text: str) -> int:
            raise OSError(errno.EBADF, os.strerror(errno.EBADF))

        def flush(self) -> None:
            pass

    monkeypatch.setattr("sys.stdout", ReadOnly())
    assert main(["lint", str(project / "grammars")]) == 2
    err = capsys.readouterr().err
    assert f"cannot write the report to standard output: {os.strerror(errno.EBADF)}" in err
    assert "internal error" not in err


@pytest.mark.parametrize("args", [["--format", "sarif"], ["--list"]])
def test_a_reader_that_goes_away_ends_the_report_quietly(project, args):
    """``clarc lint ... | head``: no error, and the exit status is still the lint's."""
    proc = subprocess.Popen([sys.executable, "-m", "clarc", "lint", *args, str(project / "grammars")],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, cwd=project)
    assert proc.stdout is not None and proc.stderr is not None
    proc.stdout.close()  # the reader is gone before the report is written
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=120) == (0 if "--list" in args else 1)
    assert err == ""
