"""The console's side of the CGAmed store: clinicians' accounts, logins, the audit log, sign-offs.

Passwords are kept as scrypt hashes (the standard library's
:func:`hashlib.scrypt`, OpenSSL's implementation: a memory-hard KDF, so no
extra dependency on the robot's computer), each with its own random salt, in
the form ``scrypt$N$r$p$salt$hash`` so the cost can be raised later without
invalidating the old ones.

Every view and every edit of patient data goes to ``audit`` (who, what,
when); every login attempt to ``logins``, which also paces repeated failures.

>>> from clarc.session.store import Store
>>> with Store(":memory:") as db:
...     add_clinician(db, "C7", "Dr. Vega", "a long secret")
...     ok = authenticate(db, "C7", "a long secret")["id"]
...     bad = authenticate(db, "C7", "wrong")
>>> ok, bad
('C7', None)
"""

from __future__ import annotations

import base64
import hashlib
import hmac
import re
import secrets
from datetime import datetime, timedelta, timezone
from typing import Any

from clarc.session.store import InvalidResultsError, Store, StoreError

SCRYPT = {"n": 2**14, "r": 8, "p": 1}  # ~16 MiB, ~50 ms: OWASP's minimum for scrypt
MIN_PASSWORD = 8
CLINICIAN_ID = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.-]{0,39}")
FAIL_WINDOW = timedelta(minutes=15)  # failed logins counted over this long
FREE_FAILURES = 3  # then each failure costs more time before the answer (see failure_delay)


def hash_password(password: str) -> str:
    salt = secrets.token_bytes(16)
    key = hashlib.scrypt(password.encode(), salt=salt, dklen=32, **SCRYPT)
    return "scrypt${n}${r}${p}$".format(**SCRYPT) + "$".join(
        base64.b64encode(x).decode() for x in (salt, key))


def verify_password(password: str, stored: str | None) -> bool:
    """Whether ``password`` is the one ``stored`` was made from (constant-time compare)."""
    try:
        kind, n, r, p, salt, key = (stored or "").split("$")
        if kind != "scrypt":
            return False
        want = base64.b64decode(key)
        got = hashlib.scrypt(password.encode(), salt=base64.b64decode(salt), dklen=len(want),
                             n=int(n), r=int(r), p=int(p), maxmem=2**26)
    except (ValueError, TypeError):
        return False
    return hmac.compare_digest(got, want)


def check_id(clinician: str) -> str:
    if not isinstance(clinician, str) or not CLINICIAN_ID.fullmatch(clinician):
        raise InvalidResultsError(f"a clinician id is 1 to 40 letters, digits, '_', '.' or '-', "
                                  f"starting with a letter or digit; not {str(clinician)[:50]!r}")
    return clinician


def add_clinician(store: Store, clinician: str, name: str, password: str) -> None:
    """A clinician who can log in to the console. One known from sessions only (no
    password yet) gets an account; one that has an account already is refused.

    Raises:
        InvalidResultsError: a bad id or name, or a password shorter than MIN_PASSWORD.
        StoreError: the clinician has an account already.
    """
    check_id(clinician)
    if not isinstance(name, str) or not name.strip() or len(name) > 100 or "\n" in name:
        raise InvalidResultsError("a clinician's name is 1 to 100 characters on one line")
    if len(password) < MIN_PASSWORD:
        raise InvalidResultsError(f"a password has at least {MIN_PASSWORD} characters")
    hashed = hash_password(password)
    with store.transaction() as db:
        row = db.execute("SELECT password FROM clinicians WHERE id = ?", (clinician,)).fetchone()
        if row is not None and row[0] is not None:
            raise StoreError(f"clinician {clinician} has an account already")
        db.execute("INSERT INTO clinicians(id, name, password, disabled) VALUES (?, ?, ?, 0) "
                   "ON CONFLICT(id) DO UPDATE SET name = excluded.name, password = excluded.password, "
                   "disabled = 0", (clinician, name.strip(), hashed))


def clinicians(store: Store) -> list[dict[str, Any]]:
    """Every clinician: id, name, whether they have an account and whether it is disabled."""
    return [{"id": r["id"], "name": r["name"], "account": r["password"] is not None,
             "disabled": bool(r["disabled"])}
            for r in store.query("SELECT id, name, password, disabled FROM clinicians ORDER BY id")]


def disable(store: Store, clinician: str) -> None:
    """The clinician can no longer log in (their records stay)."""
    with store.transaction() as db:
        if db.execute("UPDATE clinicians SET disabled = 1 WHERE id = ?", (check_id(clinician),)).rowcount == 0:
            raise StoreError(f"no clinician {clinician} in {store.path}")


def is_active(store: Store, clinician: str) -> bool:
    rows = store.query("SELECT disabled, password FROM clinicians WHERE id = ?", (clinician,))
    return bool(rows) and not rows[0]["disabled"] and rows[0]["password"] is not None


def failures(store: Store, username: str, now: datetime | None = None) -> int:
    """Failed logins for ``username`` in the last FAIL_WINDOW (since the last success)."""
    since = ((now or datetime.now(timezone.utc)) - FAIL_WINDOW).isoformat(timespec="seconds")
    rows = store.query("SELECT ok FROM logins WHERE username = ? AND at >= ? ORDER BY id DESC LIMIT 50",
                       (username[:100], since))
    n = 0
    for r in rows:
        if r["ok"]:
            break
        n += 1
    return n


def failure_delay(n: int) -> float:
    """Seconds a login waits before answering after ``n`` recent failures: 0 for the
    first FREE_FAILURES, then 1, 2, 4, ... up to 8."""
    return 0.0 if n < FREE_FAILURES else float(min(8, 2 ** (n - FREE_FAILURES)))


def authenticate(store: Store, username: str, password: str, address: str = "") -> dict[str, Any] | None:
    """The clinician whose account, not disabled, has this password; else None. Every
    attempt is recorded (``logins``) and audited."""
    rows = store.query("SELECT id, name, password, disabled FROM clinicians WHERE id = ?", (username[:100],))
    # A wrong username costs as much as a wrong password (one scrypt): no timing tells which it was.
    stored = rows[0]["password"] if rows else _dummy()
    good = verify_password(password, stored) and bool(rows) and not rows[0]["disabled"]
    with store.transaction() as db:
        db.execute("INSERT INTO logins(at, username, ok, address) VALUES (?, ?, ?, ?)",
                   (_now(), username[:100], int(good), address[:100]))
    audit(store, username[:100] if good else None, "login" if good else "login failed",
          f"as {username[:100]!r} from {address[:100] or 'unknown'}"
          + ("" if good or not rows or not rows[0]["disabled"] else " (account disabled)"))
    return {"id": rows[0]["id"], "name": rows[0]["name"]} if good else None


def audit(store: Store, clinician: str | None, action: str, what: str = "", *,
          session: int | None = None, patient: str | None = None) -> None:
    """Who did what to which patient's data, and when."""
    with store.transaction() as db:
        db.execute("INSERT INTO audit(at, clinician, action, what, session, patient) VALUES (?, ?, ?, ?, ?, ?)",
                   (_now(), clinician, action[:100], what[:500], session, patient))


def audit_log(store: Store, limit: int = 200, clinician: str | None = None) -> list[dict[str, Any]]:
    """The newest entries first."""
    sql, args = "SELECT * FROM audit", []  # type: ignore[var-annotated]
    if clinician is not None:
        sql, args = sql + " WHERE clinician = ?", [clinician]
    return [dict(r) for r in store.query(sql + " ORDER BY id DESC LIMIT ?", [*args, limit])]


def sign_off(store: Store, session: int, clinician: str, note: str = "") -> None:
    """The clinician has checked the session's results (and any review they made).

    Raises:
        StoreError: the session has no results yet, or items still wait for review.
    """
    s = store.session(session)
    if not s["has_results"]:
        raise StoreError(f"session {session} has no results to sign off yet")
    waiting = [n for n, it in s["items"].items() if it.get("status") == "pending_review"
               and it.get("reviewed_score") is None]
    if waiting:
        raise StoreError(f"session {session}: score {', '.join(waiting)} first (they wait for your review)")
    if (s.get("status") != "done" or s.get("band_note")) and not note.strip():
        why = s.get("band_note") or f"the session is {s.get('status')}"
        raise StoreError(f"session {session}: {why}; say in the note why you sign it off as it is")
    with store.transaction() as db:
        db.execute("INSERT INTO signoffs(session, clinician, note, at) VALUES (?, ?, ?, ?)",
                   (session, clinician, note[:500], _now()))


def signoffs(store: Store, session: int) -> list[dict[str, Any]]:
    return [dict(r) for r in store.query(
        "SELECT s.clinician, c.name, s.note, s.at FROM signoffs s JOIN clinicians c ON c.id = s.clinician "
        "WHERE s.session = ? ORDER BY s.id", (session,))]


_DUMMY: list[str] = []


def _dummy() -> str:
    """A hash no password matches, made once (an unknown username costs one scrypt, as a known one)."""
    if not _DUMMY:
        _DUMMY.append(hash_password(secrets.token_urlsafe(16)))
    return _DUMMY[0]


def failures_from(store: Store, address: str, now: datetime | None = None) -> int:
    """Failed logins from ``address`` (any username) in the last FAIL_WINDOW."""
    since = ((now or datetime.now(timezone.utc)) - FAIL_WINDOW).isoformat(timespec="seconds")
    return int(store.query("SELECT COUNT(*) AS n FROM logins WHERE address = ? AND at >= ? AND ok = 0",
                           (address[:100], since))[0]["n"])


def _now() -> str:
    return datetime.now(timezone.utc).isoformat(timespec="seconds")
