"""The report: a table per workload, and the project's targets evaluated from the figures."""

from __future__ import annotations

import sys
from typing import Any

from tools._bench_common import fmt_bytes, fmt_ratio, fmt_s, fmt_us
from tools.bench_rete.common import PHASES, Backends, Config
from tools.bench_rete.join import join_check

def ratio(num: float | None, den: float | None) -> float | None:
    if num is None or den is None or den <= 0:
        return None
    return num / den


def cell_us(e: dict[str, Any] | None, phase: str) -> str:
    if e is None:
        return "-"
    c = e[phase]
    if c.get("us_per_change") is None:
        return "-"
    mark = ""
    if "samples" in c:
        mark = "~*" if c["estimated_from_previous"] else "~"
    return mark + fmt_us(c["us_per_change"])


def us_of(res: dict[str, Any], engine: str, phase: str) -> float | None:
    e = res["engines"].get(engine)
    return None if e is None else e[phase].get("us_per_change")


def render_join(con: Any, table_cls: Any, box: Any, results: list[dict[str, Any]],
                cfg: Config, be: Backends) -> None:
    con.print()
    con.print("[bold](a) Two-edge join[/bold] x -p-> y {w: $w}, y -q-> z over N edges: µs per "
              "change (phase time / changes); X/CLARC > 1 means CLARC is faster. "
              "~ = extrapolated from sampled re-matches, ~* = cost of the previous phase.")
    t = table_cls(box=box.SIMPLE_HEAVY)
    for col in ("N", "phase", "changes", "CLARC", "DSR alone", "CLARC-DSR", "CLIPS", "experta",
                "naive VF2", "recompute\njoin", "CLIPS/\nCLARC", "experta/\nCLARC",
                "VF2/\nCLARC", "join/\nCLARC", "matches", "check"):
        t.add_column(col, justify="left" if col in ("phase", "check") else "right")
    for res in results:
        for j, phase in enumerate(PHASES):
            c = us_of(res, "clarc", phase)
            d = us_of(res, "dsr", phase)
            ok, text = join_check(res, phase)
            t.add_row(f"{res['n']:,}" if j == 0 else "", phase,
                      f"{res['engines']['clarc'][phase]['changes']:,}",
                      fmt_us(c), fmt_us(d), fmt_us(None if c is None or d is None else c - d),
                      cell_us(res["engines"].get("clips"), phase),
                      cell_us(res["engines"].get("experta"), phase),
                      cell_us(res["engines"].get("vf2"), phase),
                      cell_us(res["engines"].get("recompute"), phase),
                      fmt_ratio(ratio(us_of(res, "clips", phase), c)),
                      fmt_ratio(ratio(us_of(res, "experta", phase), c)),
                      fmt_ratio(ratio(us_of(res, "vf2", phase), c)),
                      fmt_ratio(ratio(us_of(res, "recompute", phase), c)),
                      f"{res['engines']['clarc'][phase]['matches']:,}",
                      text if ok else f"[red]{text}[/red]", end_section=j == len(PHASES) - 1)
    con.print(t)
    notes = []
    if be.clips is None:
        notes.append(f"CLIPS unavailable: {be.clips_reason}")
    if be.experta is None:
        notes.append(f"experta unavailable: {be.experta_reason}")
    else:
        notes.append(f"experta run only for N <= {cfg.experta_max:,} (--experta-max; its cost "
                     "per change grows with N)")
    notes.append(f"naive VF2 run only for N <= {cfg.naive_max:,} (--naive-max); re-matches "
                 f"after {cfg.naive_samples} change(s) per phase, the last at its end (a lower "
                 f"bound for VF2); recompute join after 10; budget {cfg.naive_budget:.0f} s "
                 "per size and baseline")
    for res in results:
        v = res["engines"].get("vf2")
        spent = f", VF2 spent {v['budget_spent_s']:.0f} s" if v else ""
        sc = res["set_check"]
        sets = "equal" if sc["equal"] else f"DIFFER (missing {sc['missing']}, extra {sc['extra']})"
        notes.append(f"N={res['n']:,}: {res['nodes']:,} nodes; CLARC setup (nodes + attach) "
                     f"{fmt_s(res['clarc_setup_s'])}; final CLARC match set vs recompute join: "
                     f"{sets}{spent}")
    for n in notes:
        con.print("  " + n)


def render_memory(con: Any, table_cls: Any, box: Any, results: list[dict[str, Any]]) -> None:
    rows = [r for r in results if "memory" in r]
    if not rows:
        return
    con.print()
    con.print("[bold]Matcher memory at the end of (a)[/bold] (tracemalloc, live bytes allocated "
              "in clarc/rete; fresh = a new matcher attached to the same final graph)")
    t = table_cls(box=box.SIMPLE_HEAVY)
    for col in ("N", "alpha WMEs", "matches", "tokens", "matcher bytes", "B/match", "B/token",
                "B/(WME+token)", "fresh bytes", "fresh tokens", "token-key map"):
        t.add_column(col, justify="right")
    for r in rows:
        m = r["memory"]
        t.add_row(f"{r['n']:,}", f"{m['alpha_wmes']:,}", f"{m['matches']:,}", f"{m['tokens']:,}",
                  fmt_bytes(m["bytes"]), f"{m['bytes_per_match']:,.0f}",
                  f"{m['bytes_per_token']:,.0f}",
                  f"{m['bytes'] / max(1, m['alpha_wmes'] + m['tokens']):,.0f}",
                  fmt_bytes(m["fresh_bytes"]), f"{m['fresh_tokens']:,}",
                  f"{m['token_key_entries']:,}")
    con.print(t)


def render_manners(con: Any, table_cls: Any, box: Any, rows: list[dict[str, Any]],
                   cfg: Config, be: Backends) -> None:
    con.print()
    con.print("[bold](b) Miss Manners as graph rules[/bold]: load = facts in with the rules "
              "defined, run = the firing loop; X/CLARC compares run times.")
    t = table_cls(box=box.SIMPLE_HEAVY)
    for col in ("guests", "engine", "load", "run", "firings", "µs/firing", "run X/CLARC",
                "runs", "check"):
        t.add_column(col, justify="left" if col in ("engine", "check") else "right")
    for row in rows:
        base = row["engines"]["clarc"]["run_s"]
        names = list(row["engines"])
        for j, name in enumerate(names):
            r = row["engines"][name]
            ok = r["firings"] == row["guests"] and r["all_valid"]
            check = "ok" if ok else f"[red]firings {r['firings']}, {r['valid']}[/red]"
            t.add_row(str(row["guests"]) if j == 0 else "", name, fmt_s(r["load_s"]),
                      fmt_s(r["run_s"]), str(r["firings"]),
                      fmt_us(r["run_s"] / max(1, r["firings"]) * 1e6),
                      fmt_ratio(ratio(r["run_s"], base)), str(r["runs"]), check,
                      end_section=j == len(names) - 1)
    con.print(t)
    if be.experta is not None:
        con.print(f"  experta run only up to {cfg.experta_guests_max} guests "
                  "(--experta-guests-max)")
    else:
        con.print(f"  experta unavailable: {be.experta_reason}")
    if be.clips is None:
        con.print(f"  CLIPS unavailable: {be.clips_reason}")


def render_stream(con: Any, table_cls: Any, box: Any, res: dict[str, Any], overhead: float) -> None:
    con.print()
    con.print(f"[bold](c) Grammars {', '.join(res['grammars'])} on a stream of DSR changes[/bold]: "
              f"{res['nodes']:,} nodes, {res['edges']:,} edges; matcher attach "
              f"{fmt_s(res['attach_s'])}; {res['match_changes']:,} match changes published; "
              f"{res['rejected']} edits rejected by the DSR; timer ~{overhead:.0f} ns (not subtracted)")
    t = table_cls(box=box.SIMPLE_HEAVY)
    for col in ("changes", "count", "edit->pub p50", "edit->pub p99", "commit->pub p50",
                "commit->pub p99", "whole edit p50", "whole edit p99", "max"):
        t.add_column(col, justify="left" if col == "changes" else "right")
    for kind in ("all", "grammar", "filler"):
        lat = res["latency"][kind]
        t.add_row(kind, f"{lat['edit']['n']:,}", fmt_us(lat["edit_pub"]["p50_us"]),
                  fmt_us(lat["edit_pub"]["p99_us"]), fmt_us(lat["commit_pub"]["p50_us"]),
                  fmt_us(lat["commit_pub"]["p99_us"]), fmt_us(lat["edit"]["p50_us"]),
                  fmt_us(lat["edit"]["p99_us"]), fmt_us(lat["edit"]["max_us"]))
    con.print(t)
    bad, unchecked = [], {}
    for k, chk in enumerate(res["checks"]):
        for rule, c in chk.items():
            if "skipped" in c:
                unchecked[rule] = c["skipped"]
            elif not c["equal"]:
                bad.append(f"check {k + 1}: {rule} clarc={c['clarc']} naive={c['naive']}")
    final = ", ".join(f"{r}={n}" for r, n in res["final_matches"].items())
    verdict = "[red]" + "; ".join(bad) + "[/red]" if bad else \
        f"match sets equal to naive_matches at {len(res['checks'])} points"
    con.print(f"  final matches: {final}; check: {verdict}")
    for rule, why in unchecked.items():
        con.print(f"  rule {rule} not checked against naive_matches: {why}")
    for name, why in res["skipped"].items():
        con.print(f"  [red]grammar {name} left out: {why}[/red]")


def evaluate_targets(join: list[dict[str, Any]], manners: list[dict[str, Any]]) -> list[dict[str, Any]]:
    out: list[dict[str, Any]] = []

    def verdict(name: str, pairs: list[tuple[str, float | None]], need: float) -> None:
        vals = [(w, r) for w, r in pairs if r is not None]
        if not vals:
            out.append({"target": name, "met": None, "detail": "not measured"})
            return
        worst = min(vals, key=lambda x: x[1])
        met = sum(1 for _, r in vals if r >= need)
        out.append({"target": name, "met": met == len(vals),
                    "detail": f"{met}/{len(vals)} cells; worst {fmt_ratio(worst[1])} ({worst[0]}), "
                              f"best {fmt_ratio(max(r for _, r in vals))}"})

    def join_pairs(engine: str, sizes: set[int] | None = None) -> list[tuple[str, float | None]]:
        return [(f"N={r['n']:,} {p}", ratio(us_of(r, engine, p), us_of(r, "clarc", p)))
                for r in join for p in PHASES if sizes is None or r["n"] in sizes]

    def manners_pairs(engine: str) -> list[tuple[str, float | None]]:
        return [(f"{row['guests']} guests", ratio(row["engines"][engine]["run_s"],
                                                  row["engines"]["clarc"]["run_s"]))
                for row in manners if engine in row["engines"]]
    verdict("(a) CLARC per change <= CLIPS (CLIPS/CLARC >= 1)", join_pairs("clips"), 1.0)
    verdict("(b) CLARC per firing <= CLIPS (CLIPS/CLARC >= 1)", manners_pairs("clips"), 1.0)
    verdict("(a) >= 10x faster than experta", join_pairs("experta"), 10.0)
    verdict("(b) >= 10x faster than experta", manners_pairs("experta"), 10.0)
    verdict("(a) >= 100x faster than naive VF2 re-matching at N=20k",
            join_pairs("vf2", {20000}), 100.0)
    verdict("(info) vs recompute hash join at N=20k (not a target)",
            join_pairs("recompute", {20000}), 100.0)
    return out


def render(meta: dict[str, Any], vers: dict[str, Any], cfg: Config, be: Backends,
           results: dict[str, Any], overhead: float, total_s: float) -> None:
    from rich import box
    from rich.console import Console
    from rich.table import Table

    con = Console(width=None if sys.stdout.isatty() else 190, highlight=False)
    con.print("[bold]CLARC matcher benchmark[/bold] (tools.bench_rete"
              + (", --quick" if cfg.quick else "") + ")")
    con.print(f"date {meta['date']} | {meta['platform']} | {meta['cpu_model']} | "
              f"{meta['cpu_count']} CPUs | Python {meta['python']} ({meta['implementation']})")
    if meta.get("loadavg_at_start"):
        con.print("load average at start " + " ".join(f"{x:.2f}" for x in meta["loadavg_at_start"]))
    ex = vers["experta"] or f"unavailable ({vers['experta_reason']})"
    cl = (f"clipspy {vers['clipspy']} (CLIPS {vers['clips']})" if be.clips is not None
          else f"clipspy unavailable ({vers['clips_reason']})")
    con.print(f"clarc {vers['clarc']} | {cl} | experta {ex} | networkx {vers['networkx']} | "
              f"seed {cfg.seed}")
    if results.get("join"):
        render_join(con, Table, box, results["join"], cfg, be)
        render_memory(con, Table, box, results["join"])
    if results.get("manners"):
        render_manners(con, Table, box, results["manners"], cfg, be)
    if results.get("stream"):
        render_stream(con, Table, box, results["stream"], overhead)
    targets = results.get("targets") or []
    if targets:
        con.print()
        t = Table(box=box.SIMPLE_HEAVY, title="targets", title_justify="left")
        for col in ("target", "met", "detail"):
            t.add_column(col)
        for tg in targets:
            met = {True: "[green]yes[/green]", False: "[red]no[/red]", None: "-"}[tg["met"]]
            t.add_row(tg["target"], met, tg["detail"])
        con.print(t)
    con.print(f"total run time {total_s:.0f} s")
