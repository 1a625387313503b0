#!/usr/bin/env bash
# The package works once installed: build the wheel, install it (not editable)
# into a fresh venv, and from a folder outside the checkout run a session,
# `clarc lint` and `clarc test` on a user's project made there. CI runs it
# after the test suite; run it yourself with `tools/check_installed.sh`.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
PY=${PYTHON:-python3}
work=$(mktemp -d /tmp/clarc-installed.XXXXXX)
trap 'rm -rf "$work"' EXIT
say() { printf '\033[1m[installed]\033[0m %s\n' "$*" >&2; }

say "building the wheel"
"$PY" -m pip wheel -q --no-deps -w "$work/dist" "$here" >/dev/null
wheel=$(ls "$work"/dist/clarc-*.whl)
say "installing $(basename "$wheel") into a fresh venv"
"$PY" -m venv "$work/venv"
"$work/venv/bin/python" -m pip install -q --upgrade pip >/dev/null
"$work/venv/bin/python" -m pip install -q "$wheel"
clarc="$work/venv/bin/clarc"

cd "$work"  # nowhere near the checkout: everything must come from the package
if "$work/venv/bin/python" -c "import clarc, sys; sys.exit(not clarc.__file__.startswith('$here'))"; then
  say "clarc is imported from the checkout, not the wheel"; exit 1
fi

say "a session (leaves_then_returns) from $work"
"$clarc" run --scenario leaves_then_returns --out "$work/out" --db "$work/cga.db" --quiet
"$work/venv/bin/python" - "$work/out/results.json" <<'EOF'
import json, sys
r = json.load(open(sys.argv[1]))
assert r["status"] == "done" and r["answered"] == 9 and r["skipped"] == 1, r
print(f"results: {r['status']}, total {r['total']}/{r['max_total']}")
EOF
"$clarc" sessions list --db "$work/cga.db"

say "a user's project: one of the package's grammars with its rule tests, linted and tested"
data=$("$work/venv/bin/python" -c "from clarc.resources import package_dir; print(package_dir('grammars'))")
onto=$("$work/venv/bin/python" -c "from clarc.resources import package_dir; print(package_dir('ontology'))")
mkdir -p "$work/project/grammars/tests/snapshots"
cp "$data/speech.yaml" "$work/project/grammars/"
cp "$data/tests/speech.test.yaml" "$work/project/grammars/tests/"
cp "$data"/tests/snapshots/*.yaml "$work/project/grammars/tests/snapshots/"
printf '[tool.clarc]\nontology = "%s"\n' "$onto" > "$work/project/pyproject.toml"
cd "$work/project"
"$clarc" lint grammars/
"$clarc" test grammars/tests/

say "a project that adds an agent (examples/absence_watch): linted, tested, run"
cp -r "$here/examples/absence_watch" "$work/absence_watch"
cd "$work/absence_watch"
"$clarc" lint grammars/
"$clarc" test grammars/tests/
"$clarc" run --scenario leaves_then_returns --out "$work/aw" --db "$work/aw.db" --quiet
grep -q '"agent": "absence_watch", "rule": "patient_out_of_view", "phase": "done"' "$work/aw/journal.jsonl" || {
  say "the project's agent did not fire in the session"; exit 1; }
say "the same project distributed: every agent, the project's too, a clarc agent process"
"$clarc" run --distributed --scenario leaves_then_returns --out "$work/awd" --db "$work/awd.db" --quiet
test -f "$work/awd/agents/absence_watch.log" || { say "the project's agent had no process of its own"; exit 1; }
"$work/venv/bin/python" - "$work/aw/results.json" "$work/awd/results.json" <<'EOF'
import json, sys
one, many = ({k: v for k, v in json.load(open(p)).items() if k not in ("started", "ended")} for p in sys.argv[1:])
assert one == many, [k for k in one if one[k] != many.get(k)]
print("distributed: the same results as in one process")
EOF
say "the console from the wheel: its templates and static files are in the package"
printf 'a console password\n' > "$work/pw.txt"
"$clarc" clinicians add C01 --name "Dr. Wheel" --password-file "$work/pw.txt" --db "$work/cga.db"
"$work/venv/bin/python" - "$clarc" "$work" <<'EOF'
import re, subprocess, sys, time, urllib.request
clarc, work = sys.argv[1:]
proc = subprocess.Popen([clarc, "serve", "--db", f"{work}/cga.db", "--port", "0", "--runs", f"{work}/runs"],
                        stderr=subprocess.PIPE, text=True)
try:
    deadline, url = time.monotonic() + 60, None
    while url is None and time.monotonic() < deadline:
        m = re.search(r"(http://127\.0\.0\.1:\d+/)", proc.stderr.readline())
        url = m.group(1) if m else None
    assert url, "clarc serve did not say where it listens"
    page = urllib.request.urlopen(url + "login", timeout=10).read().decode()
    assert 'name="csrf_token"' in page and 'name="username"' in page, page[:300]
    for asset in ("console.css", "console.js", "live.js", "dsr.js", "tablet.js"):
        assert urllib.request.urlopen(url + "static/" + asset, timeout=10).status == 200, asset
    print("console: the login page and every asset, served from the installed package")
finally:
    proc.terminate()
    proc.wait(20)
EOF
say "ok: the installed wheel runs a session, lints and tests, runs a project's own agent, distributed too, serves the console"
