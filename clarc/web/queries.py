"""The console's reads of the store: each page's rows, in one or two indexed
queries with a LIMIT, so a page costs the same with 100 sessions or 100,000
(the store's own :meth:`~clarc.session.store.Store.sessions` reads every row)."""

from __future__ import annotations

import json
from typing import Any

from clarc.session.compare import compare as compare_sessions
from clarc.session.store import Store, UnknownSessionError

# A session's final total: the latest review of each item, else the robot's score.
FINAL = ("(SELECT SUM(COALESCE((SELECT r.score FROM reviews r WHERE r.session = i.session AND r.item = i.item "
         "ORDER BY r.id DESC LIMIT 1), i.score)) FROM item_results i WHERE i.session = s.id)")
COLUMNS = ("s.id, s.patient, p.name AS patient_name, s.protocol, s.lang, s.room, s.status, s.scheduled_at, "
           "s.started, s.total, s.max_total, s.answered, s.skipped, s.clinician_called, "
           "(SELECT COUNT(*) FROM item_results i WHERE i.session = s.id AND i.status = 'pending_review' "
           " AND NOT EXISTS (SELECT 1 FROM reviews r WHERE r.session = i.session AND r.item = i.item)) AS waiting")


def _rows(store: Store, sql: str, args: tuple[Any, ...] = ()) -> list[dict[str, Any]]:
    return [dict(r) for r in store.query(sql, args)]


def patients(store: Store, q: str = "", limit: int = 100) -> list[dict[str, Any]]:
    like = f"%{q.replace('%', '').replace('_', '')}%"
    return _rows(store, "SELECT p.id, p.name, (SELECT COUNT(*) FROM sessions s WHERE s.patient = p.id) AS sessions, "
                 "(SELECT MAX(COALESCE(s.started, s.scheduled_at)) FROM sessions s WHERE s.patient = p.id) AS last "
                 "FROM patients p WHERE p.id LIKE ? OR p.name LIKE ? ORDER BY p.name, p.id LIMIT ?",
                 (like, like, limit))


def rooms(store: Store) -> list[dict[str, Any]]:
    out = []
    for r in _rows(store, "SELECT id, name, site FROM rooms ORDER BY id LIMIT 100"):
        try:
            site = json.loads(r["site"]) if r["site"] else {}
        except ValueError:
            site = {}
        out.append({"id": r["id"], "name": r["name"] or r["id"],
                    "site": ", ".join(str(v) for v in site.values()) if isinstance(site, dict) else ""})
    return out


def today(store: Store, q: str = "") -> dict[str, Any]:
    return {
        "scheduled": _rows(store, f"SELECT {COLUMNS} FROM sessions s JOIN patients p ON p.id = s.patient "
                           "WHERE s.status = 'scheduled' ORDER BY s.scheduled_at IS NULL, s.scheduled_at, s.id "
                           "LIMIT 100"),
        "recent": _rows(store, f"SELECT {COLUMNS}, {FINAL} AS final_total FROM sessions s JOIN patients p "
                        "ON p.id = s.patient WHERE s.status != 'scheduled' ORDER BY s.id DESC LIMIT 15"),
        "patients": patients(store, q, 50),
        "rooms": rooms(store),
    }


def session_page(store: Store, page: int, size: int) -> tuple[list[dict[str, Any]], int]:
    total = store.query("SELECT COUNT(*) AS n FROM sessions")[0]["n"]
    rows = _rows(store, f"SELECT {COLUMNS}, {FINAL} AS final_total FROM sessions s JOIN patients p "
                 "ON p.id = s.patient ORDER BY s.id DESC LIMIT ? OFFSET ?", (size, (page - 1) * size))
    return rows, total


def patient(store: Store, pid: str) -> dict[str, Any]:
    row = store.query("SELECT id, name FROM patients WHERE id = ?", (pid,))
    if not row:
        raise UnknownSessionError(f"no patient {pid!r}")
    sessions = _rows(store, f"SELECT {COLUMNS}, {FINAL} AS final_total FROM sessions s JOIN patients p "
                     "ON p.id = s.patient WHERE s.patient = ? ORDER BY s.id DESC LIMIT 500", (pid,))
    return {"id": row[0]["id"], "name": row[0]["name"], "sessions": sessions}


def compare(store: Store, ids: list[int]) -> dict[str, Any]:
    """Sessions of one patient and protocol side by side (clarc.session.compare), with the trend."""
    c = compare_sessions(store, ids)
    return {**c, "trend": trend(c["sessions"], c["totals"], c["max"])}


def trend(sessions: list[dict[str, Any]], totals: list[Any], top: Any, w: int = 480, h: int = 160) -> dict[str, Any]:
    """The totals as points of an SVG polyline (drawn by the template, no script)."""
    pts = [(i, t) for i, t in enumerate(totals) if t is not None]
    top = top or max([t for _, t in pts] + [1])
    n = max(len(totals) - 1, 1)
    xy = [(30 + i * (w - 50) / n, h - 20 - (t / top) * (h - 40), t, sessions[i]) for i, t in pts]
    return {"w": w, "h": h, "points": " ".join(f"{x:.1f},{y:.1f}" for x, y, _, _ in xy),
            "dots": [{"x": round(x, 1), "y": round(y, 1), "total": t, "label": (s.get("started") or "")[:10],
                      "id": s["id"]} for x, y, t, s in xy], "top": top}


def notifications(store: Store, limit: int = 200) -> list[dict[str, Any]]:
    return _rows(store, "SELECT n.*, s.patient, p.name AS patient_name FROM notifications n JOIN sessions s "
                 "ON s.id = n.session JOIN patients p ON p.id = s.patient ORDER BY n.read, n.id DESC LIMIT ?",
                 (limit,))
