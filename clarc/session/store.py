"""The CGAmed results store: patients, clinicians, rooms, sessions and their scores.

One SQLite file. It is written with the standard library's :mod:`sqlite3`, not
an ORM: the schema is a handful of small tables, every write is one explicit
transaction (``BEGIN IMMEDIATE`` ... ``COMMIT``, rolled back whole on any
error), and the robot's computer needs no extra dependency to keep it.

The robot's scores (``item_results``) are never changed after a session is
saved. A clinician's correction is a row of ``reviews`` kept beside them; an
item's *final* score is its latest review if it has one, else the robot's.

Example:
    >>> with Store(":memory:") as db:
    ...     sid = db.save_results(None, {"protocol": "barthel", "patient": "P001",
    ...         "items": {"feeding": {"status": "answered", "option": 3, "score": 10,
    ...                               "by": "voice", "tries": 1}}, "max_total": 100})
    ...     db.review(sid, "feeding", 5, clinician="C01", note="needs help cutting")
    ...     s = db.session(sid)
    >>> s["items"]["feeding"]["score"], s["items"]["feeding"]["final_score"], s["final_total"]
    (10, 5, 5)
"""

from __future__ import annotations

import json
import os
import sqlite3
from collections.abc import Callable, Collection, Iterator, Mapping, Sequence
from contextlib import contextmanager
from datetime import datetime, timezone
from pathlib import Path
from types import TracebackType
from typing import Any, TypeGuard

from clarc.errors import ClarcError
from clarc.session.states import RESOLVED, ItemStatus, SessionStatus

SCHEMA_VERSION = 4  # 2: item_results.who; 3: rooms.site; 4: the console's accounts, audit, sign-offs

_SCHEMA = """
CREATE TABLE IF NOT EXISTS patients   (id TEXT PRIMARY KEY, name TEXT);
CREATE TABLE IF NOT EXISTS clinicians (id TEXT PRIMARY KEY, name TEXT, password TEXT,
                                       disabled INTEGER NOT NULL DEFAULT 0);
CREATE TABLE IF NOT EXISTS rooms      (id TEXT PRIMARY KEY, name TEXT, site TEXT);
CREATE TABLE IF NOT EXISTS sessions (
    id INTEGER PRIMARY KEY,
    patient TEXT NOT NULL REFERENCES patients(id),
    clinician TEXT REFERENCES clinicians(id),
    room TEXT REFERENCES rooms(id),
    protocol TEXT NOT NULL,
    lang TEXT NOT NULL DEFAULT 'en',
    scheduled_at TEXT,
    status TEXT NOT NULL DEFAULT 'scheduled'
        CHECK (status IN ('scheduled', 'running', 'done', 'interrupted')),
    started TEXT, ended TEXT, duration_s REAL,
    total INTEGER, max_total INTEGER, answered INTEGER, skipped INTEGER,
    clinician_called INTEGER, patient_lost INTEGER,
    out_dir TEXT, results_json TEXT
);
CREATE INDEX IF NOT EXISTS sessions_patient ON sessions(patient, protocol);
CREATE TABLE IF NOT EXISTS item_results (
    session INTEGER NOT NULL REFERENCES sessions(id) ON DELETE CASCADE,
    item TEXT NOT NULL,
    ord INTEGER NOT NULL,
    status TEXT NOT NULL,
    option INTEGER,
    score INTEGER CHECK (score IS NULL OR score >= 0),
    "by" TEXT,
    tries INTEGER NOT NULL DEFAULT 0,
    who TEXT CHECK (who IS NULL OR who IN ('patient', 'relative')),
    PRIMARY KEY (session, item)
);
CREATE TABLE IF NOT EXISTS reviews (
    id INTEGER PRIMARY KEY,
    session INTEGER NOT NULL,
    item TEXT NOT NULL,
    clinician TEXT NOT NULL REFERENCES clinicians(id),
    score INTEGER NOT NULL CHECK (score >= 0),
    note TEXT NOT NULL DEFAULT '',
    at TEXT NOT NULL,
    FOREIGN KEY (session, item) REFERENCES item_results(session, item) ON DELETE CASCADE
);
CREATE TABLE IF NOT EXISTS notifications (
    id INTEGER PRIMARY KEY,
    session INTEGER NOT NULL REFERENCES sessions(id) ON DELETE CASCADE,
    clinician TEXT NOT NULL REFERENCES clinicians(id),
    message TEXT NOT NULL,
    at TEXT NOT NULL,
    read INTEGER NOT NULL DEFAULT 0
);
CREATE INDEX IF NOT EXISTS sessions_status ON sessions(status, scheduled_at);
CREATE TABLE IF NOT EXISTS audit (
    id INTEGER PRIMARY KEY,
    at TEXT NOT NULL,
    clinician TEXT,
    action TEXT NOT NULL,
    what TEXT NOT NULL DEFAULT '',
    session INTEGER,
    patient TEXT
);
CREATE TABLE IF NOT EXISTS logins (
    id INTEGER PRIMARY KEY,
    at TEXT NOT NULL,
    username TEXT NOT NULL,
    ok INTEGER NOT NULL,
    address TEXT
);
CREATE INDEX IF NOT EXISTS logins_user ON logins(username, at);
CREATE TABLE IF NOT EXISTS signoffs (
    id INTEGER PRIMARY KEY,
    session INTEGER NOT NULL REFERENCES sessions(id) ON DELETE CASCADE,
    clinician TEXT NOT NULL REFERENCES clinicians(id),
    note TEXT NOT NULL DEFAULT '',
    at TEXT NOT NULL
);
"""
# Version 4's additions to a version-3 store (the console: clinicians' accounts,
# the audit log, failed logins, sign-offs).
_V4 = ("ALTER TABLE clinicians ADD COLUMN password TEXT;"
       "ALTER TABLE clinicians ADD COLUMN disabled INTEGER NOT NULL DEFAULT 0;"
       + _SCHEMA[_SCHEMA.index("CREATE INDEX IF NOT EXISTS sessions_status"):])

# The latest review of an item wins (reviews are kept in the order recorded).
_LATEST_REVIEW = ("(SELECT r.score FROM reviews r WHERE r.session = i.session AND r.item = i.item"
                  " ORDER BY r.id DESC LIMIT 1)")

#: The Barthel index's possible scores per item (DESIGN, Mahoney & Barthel 1965).
BARTHEL_SCORES: dict[str, tuple[int, ...]] = {
    "feeding": (0, 5, 10), "bathing": (0, 5), "grooming": (0, 5), "dressing": (0, 5, 10),
    "bowels": (0, 5, 10), "bladder": (0, 5, 10), "toilet_use": (0, 5, 10),
    "transfers": (0, 5, 10, 15), "mobility": (0, 5, 10, 15), "stairs": (0, 5, 10),
}

#: ``possible_scores(protocol, item)``: the scores an item can take, or None when unknown.
ScoreLookup = Callable[[str, str], Collection[int] | None]


#: The Get Up & Go's: the walking aid (0 none, 1 a stick, 2 a frame) and the
#: observational grade (Mathias 1986: 1 normal .. 5 severely abnormal).
GUG_SCORES: dict[str, tuple[int, ...]] = {"walking_aid": (0, 1, 2), "grade": (1, 2, 3, 4, 5)}


def known_scores(protocol: str, item: str) -> Collection[int] | None:
    """The default :data:`ScoreLookup`: the Barthel index's table and the Get Up & Go's."""
    table = {"barthel": BARTHEL_SCORES, "get_up_and_go": GUG_SCORES}.get(protocol, {})
    return table.get(item)


ITEM_STATUSES = RESOLVED  # the outcomes an item is stored with
SITE_KEYS = ("city", "country", "region", "building", "floor")
"""What a room's site names (:meth:`Store.set_site`)."""
WHO = ("patient", "relative")  # who answered an item


class StoreError(ClarcError):
    """The CGAmed store refused a request or cannot be read."""


class UnknownSessionError(StoreError, LookupError):
    """No session (or no item in it) has the id asked for."""


class InvalidResultsError(StoreError, ValueError):
    """A results dict or a review does not follow the results.json format."""


BUSY_TIMEOUT_S = 30.0
"""How long a write waits for another process's lock before the store gives up."""


def _create_private(path: Path) -> None:
    """Create the store file readable by its owner only (0600, whatever the
    umask): it holds patient data. SQLite gives its journal files the
    database file's permissions."""
    if path.exists():
        return
    try:
        fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    except FileExistsError:
        return  # another process made it first
    os.close(fd)
    os.chmod(path, 0o600)


def _now() -> str:
    return datetime.now(timezone.utc).isoformat(timespec="seconds")


def _is_int(v: object) -> TypeGuard[int]:
    return isinstance(v, int) and not isinstance(v, bool)


class Store:
    """A CGAmed store in one SQLite file, created (schema and all) on first open.

    Args:
        path: the database file, or ``":memory:"``.
        possible_scores: tells which scores an item may take; robot scores and
            reviews outside them are refused. Defaults to :func:`known_scores`.
    """

    def __init__(self, path: str | Path, *, possible_scores: ScoreLookup = known_scores) -> None:
        self.path = str(path)
        self.possible_scores = possible_scores
        try:
            if self.path != ":memory:":
                _create_private(Path(self.path))
            # isolation_level=None: no implicit transactions, only the ones we open.
            # timeout: another robot or the console may hold the write lock a moment.
            self._db = sqlite3.connect(self.path, isolation_level=None, timeout=BUSY_TIMEOUT_S)
        except OSError as e:
            raise StoreError(f"{self.path}: cannot open the CGAmed store ({e.strerror or e})") from e
        except sqlite3.Error as e:
            raise StoreError(f"{self.path}: cannot open the CGAmed store ({e})") from e
        try:
            self._db.row_factory = sqlite3.Row
            self._db.execute("PRAGMA foreign_keys = ON")
            self._migrate()
        except (sqlite3.Error, StoreError) as e:
            self._db.close()
            if isinstance(e, StoreError):
                raise
            raise StoreError(f"{self.path}: not a CGAmed store ({e})") from e

    def _migrate(self) -> None:
        version = self._db.execute("PRAGMA user_version").fetchone()[0]
        if version == 0:
            # Two first runs at once: both may read version 0; the write lock
            # (BEGIN IMMEDIATE) lets one create the schema, and the other,
            # reading the version again inside its own transaction, finds it made.
            with self._tx() as db:
                version = db.execute("PRAGMA user_version").fetchone()[0]
                if version == 0:
                    for stmt in filter(str.strip, _SCHEMA.split(";")):
                        db.execute(stmt)
                    db.execute(f"PRAGMA user_version = {SCHEMA_VERSION}")
                    version = SCHEMA_VERSION
        if version == 1:  # who answered each item: a column of its own since version 2
            with self._tx() as db:
                if db.execute("PRAGMA user_version").fetchone()[0] == 1:
                    db.execute("ALTER TABLE item_results ADD COLUMN who TEXT "
                               "CHECK (who IS NULL OR who IN ('patient', 'relative'))")
                    db.execute("PRAGMA user_version = 2")
            version = 2
        if version == 2:  # where each room is (the MMSE's place orientation): since version 3
            with self._tx() as db:
                if db.execute("PRAGMA user_version").fetchone()[0] == 2:
                    db.execute("ALTER TABLE rooms ADD COLUMN site TEXT")
                    db.execute("PRAGMA user_version = 3")
            version = 3
        if version == 3:
            with self._tx() as db:
                if db.execute("PRAGMA user_version").fetchone()[0] == 3:
                    for stmt in filter(str.strip, _V4.split(";")):
                        db.execute(stmt)
                    db.execute("PRAGMA user_version = 4")
            version = 4
        if version > SCHEMA_VERSION:
            raise StoreError(f"{self.path}: schema version {version} is newer than this clarc "
                             f"knows ({SCHEMA_VERSION}): upgrade clarc")

    def close(self) -> None:
        self._db.close()

    def __enter__(self) -> Store:
        return self

    def __exit__(self, t: type[BaseException] | None, e: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.close()

    def transaction(self) -> Any:
        """One transaction for a module beside this one (:mod:`clarc.session.accounts`)."""
        return self._tx()

    def query(self, sql: str, args: Sequence[object] = ()) -> list[sqlite3.Row]:
        """Rows of a read-only query (parameters bound, never formatted in)."""
        try:
            return self._db.execute(sql, args).fetchall()
        except sqlite3.Error as e:
            raise StoreError(f"{self.path}: {e}") from e

    @contextmanager
    def _tx(self) -> Iterator[sqlite3.Connection]:
        """One transaction: committed at the end of the block, rolled back whole on any error."""
        if self._db.in_transaction:  # nested call (e.g. ensure_* inside save): join the outer one
            yield self._db
            return
        try:
            self._db.execute("BEGIN IMMEDIATE")
            try:
                yield self._db
            except BaseException:
                self._db.execute("ROLLBACK")
                raise
            self._db.execute("COMMIT")
        except sqlite3.Error as e:  # locked, disk full, read-only file...
            raise StoreError(f"{self.path}: {e}") from e
        except UnicodeEncodeError as e:  # text from a terminal that was not UTF-8
            raise InvalidResultsError(f"text that is not valid UTF-8 ({e.reason}): "
                                      "retype it in UTF-8") from e

    # ------------------------------------------------------------ people, rooms ---

    def _ensure(self, table: str, id_: str, name: str | None) -> None:
        if not isinstance(id_, str) or not id_:
            raise InvalidResultsError(f"a {table[:-1]} id must be a non-empty string, not {id_!r}")
        with self._tx() as db:
            db.execute(f"INSERT INTO {table}(id, name) VALUES (?, ?) ON CONFLICT(id) DO UPDATE "
                       "SET name = COALESCE(excluded.name, name)", (id_, name))

    def ensure_patient(self, id: str, name: str | None = None) -> None:
        """Adds the patient if new; sets the name when one is given."""
        self._ensure("patients", id, name)

    def ensure_clinician(self, id: str, name: str | None = None) -> None:
        """Adds the clinician if new; sets the name when one is given."""
        self._ensure("clinicians", id, name)

    def ensure_room(self, id: str, name: str | None = None) -> None:
        """Adds the room if new; sets the name when one is given."""
        self._ensure("rooms", id, name)

    def set_site(self, room: str, site: Mapping[str, str]) -> dict[str, str]:
        """Says where ``room`` is (:data:`SITE_KEYS`: the city, country, region, the kind
        of building, the floor), in the language the clinic's patients answer in; the
        cognitive screening's place items are judged against it. Keys left out keep
        their value. Returns the room's site.

        Raises:
            InvalidResultsError: an unknown key, or a value that is not a short text.
        """
        for key, value in site.items():
            if key not in SITE_KEYS:
                raise InvalidResultsError(f"a site has no {key!r} (it has {', '.join(SITE_KEYS)})")
            if not isinstance(value, str) or not value.strip() or len(value) > 100 or "\n" in value:
                raise InvalidResultsError(f"site {key}: a name of 1 to 100 characters on one line, not {value!r}")
        with self._tx() as db:
            self.ensure_room(room)
            merged = {**(self.site(room) or {}), **{k: v.strip() for k, v in site.items()}}
            db.execute("UPDATE rooms SET site = ? WHERE id = ?", (json.dumps(merged), room))
        return merged

    def site(self, room: str) -> dict[str, str] | None:
        """Where ``room`` is (see :meth:`set_site`), or None when nobody said."""
        row = self._db.execute("SELECT site FROM rooms WHERE id = ?", (room,)).fetchone()
        if row is None or row[0] is None:
            return None
        try:
            site = json.loads(row[0])
        except ValueError:
            return None  # written by something else than set_site: as if nobody said
        return {k: v for k, v in site.items() if k in SITE_KEYS and isinstance(v, str)} \
            if isinstance(site, dict) else None

    # ---------------------------------------------------------------- lifecycle ---

    def schedule(self, patient: str, protocol: str, *, clinician: str | None = None,
                 room: str | None = None, lang: str = "en", at: str | None = None) -> int:
        """Books a session; returns its id. Unknown patients, clinicians and rooms are added."""
        with self._tx() as db:
            self.ensure_patient(patient)
            if clinician is not None:
                self.ensure_clinician(clinician)
            if room is not None:
                self.ensure_room(room)
            cur = db.execute("INSERT INTO sessions(patient, clinician, room, protocol, lang, "
                             "scheduled_at) VALUES (?, ?, ?, ?, ?, ?)",
                             (patient, clinician, room, protocol, lang, at))
            return int(cur.lastrowid or 0)

    def _row(self, session_id: int) -> sqlite3.Row:
        if not _is_int(session_id) or not 0 < session_id < 2**63:  # SQLite's integers are 64-bit
            raise UnknownSessionError(f"no session {str(session_id)[:30]} in {self.path} "
                                      "(session ids are whole numbers from 1)")
        row = self._db.execute("SELECT * FROM sessions WHERE id = ?", (session_id,)).fetchone()
        if row is None:
            raise UnknownSessionError(f"no session {session_id} in {self.path}")
        return row

    def has_results(self, session_id: int) -> bool:
        """The session's results are stored (it is done, or was saved as interrupted)."""
        return self._row(session_id)["results_json"] is not None

    def _move(self, session_id: int, to: SessionStatus, allowed: tuple[SessionStatus, ...],
              **fields: object) -> None:
        with self._tx() as db:
            status = self._row(session_id)["status"]
            if status not in allowed:
                raise StoreError(f"session {session_id} is {status}: it cannot become {to}")
            sets = "".join(f", {k} = ?" for k in fields)
            db.execute(f"UPDATE sessions SET status = ?{sets} WHERE id = ?",
                       (to.value, *fields.values(), session_id))

    def start(self, session_id: int, started: str, out_dir: str | None = None) -> None:
        """A scheduled session begins: it is *running* from ``started`` (ISO time), writing
        its outputs (journal, results) in ``out_dir``."""
        self._move(session_id, SessionStatus.RUNNING, (SessionStatus.SCHEDULED,), started=started,
                   out_dir=out_dir)

    def mark_interrupted(self, session_id: int) -> None:
        """A scheduled or running session stopped before its results were saved (again,
        for a resumed session that stopped once more)."""
        self._move(session_id, SessionStatus.INTERRUPTED,
                   (SessionStatus.SCHEDULED, SessionStatus.RUNNING, SessionStatus.INTERRUPTED))

    # ------------------------------------------------------------------ results ---

    def save_results(self, session_id: int | None, results: Mapping[str, Any], *,
                     out_dir: str | None = None) -> int:
        """Stores a session's ``results.json`` dict (DESIGN); all of it or, on error, nothing.

        With ``session_id=None`` a new session is made from the results' patient,
        protocol and lang. The session ends *done*, or *interrupted* when
        ``results["status"] == "interrupted"``. Returns the session's id.

        Raises:
            InvalidResultsError: a field is missing or wrong (the message names it).
            UnknownSessionError: ``session_id`` is not in the store.
            StoreError: the session already has results, or is for another patient/protocol.
        """
        for key in ("protocol", "patient"):
            if not isinstance(results.get(key), str) or not results[key]:
                raise InvalidResultsError(f"results: '{key}' must be a non-empty string")
        items = results.get("items")
        if not isinstance(items, Mapping):
            raise InvalidResultsError("results: 'items' must be a mapping item id -> result")
        end_status = results.get("status", "done")
        if end_status not in (SessionStatus.DONE, SessionStatus.INTERRUPTED):
            raise InvalidResultsError(f"results: 'status' must be done or interrupted, "
                                      f"not {end_status!r}")
        status = SessionStatus(end_status)
        with self._tx() as db:
            if session_id is None:
                session_id = self.schedule(results["patient"], results["protocol"],
                                           clinician=results.get("clinician"),
                                           room=results.get("room"),
                                           lang=results.get("lang") or "en")
            row = self._row(session_id)
            if row["results_json"] is not None or row["status"] == SessionStatus.DONE:
                raise StoreError(f"session {session_id} already has results")
            for key in ("patient", "protocol"):
                if row[key] != results[key]:
                    raise StoreError(f"session {session_id} is for {key} {row[key]!r}, "
                                     f"the results for {results[key]!r}")
            # Item by item, inside the transaction: a bad one rolls back all before it.
            scores = [self._insert_item(session_id, results["protocol"], n, ord_, r)
                      for ord_, (n, r) in enumerate(items.items(), start=1)]
            review = sum(1 for r in items.values()
                         if isinstance(r, Mapping) and r.get("status") == ItemStatus.PENDING_REVIEW)
            summary = _summary(results, scores, review)
            db.execute(
                "UPDATE sessions SET status = ?, lang = ?, started = COALESCE(?, started), "
                "ended = ?, duration_s = ?, total = ?, max_total = ?, answered = ?, skipped = ?, "
                "clinician_called = ?, patient_lost = ?, out_dir = ?, results_json = ? "
                "WHERE id = ?",
                (status.value, results.get("lang") or row["lang"], results.get("started"),
                 results.get("ended"), results.get("duration_s"), *summary,
                 out_dir, json.dumps(results), session_id))
        return session_id

    def _insert_item(self, session_id: int, protocol: str, item: str, ord_: int,
                     r: object) -> int | None:
        where = f"results: item {item!r}"
        if not isinstance(r, Mapping):
            raise InvalidResultsError(f"{where}: must be a mapping with status, option, score")
        status, score, option, tries = r.get("status"), r.get("score"), r.get("option"), r.get("tries", 0)
        if status not in ITEM_STATUSES:
            raise InvalidResultsError(f"{where}: status must be one of {', '.join(ITEM_STATUSES)}, "
                                      f"not {status!r}")
        if status == ItemStatus.ANSWERED:
            self._check_score(protocol, item, score, where)
            if option is not None and (not _is_int(option) or option < 1):
                raise InvalidResultsError(f"{where}: option must be a number from 1, not {option!r}")
        elif score is not None:
            raise InvalidResultsError(f"{where}: a {status} item has no score (got {score!r})")
        if not _is_int(tries) or tries < 0:
            raise InvalidResultsError(f"{where}: tries must be an integer >= 0, not {tries!r}")
        who = r.get("who")
        if who not in (None, *WHO):
            raise InvalidResultsError(f"{where}: who must be {' or '.join(WHO)}, not {who!r}")
        self._db.execute('INSERT INTO item_results(session, item, ord, status, option, score, "by", '
                         "tries, who) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)",
                         (session_id, item, ord_, status, option, score, r.get("by"), tries, who))
        return score if status == ItemStatus.ANSWERED else None

    def _check_score(self, protocol: str, item: str, score: object, where: str) -> None:
        if not _is_int(score) or score < 0:
            raise InvalidResultsError(f"{where}: score must be an integer >= 0, not {score!r}")
        possible = self.possible_scores(protocol, item)
        if possible is not None and score not in possible:
            raise InvalidResultsError(f"{where}: {score} is not a possible score of {protocol} "
                                      f"{item} ({', '.join(map(str, sorted(possible)))})")

    # ------------------------------------------------------------------ reviews ---

    def review(self, session_id: int, item: str, score: int, *, clinician: str,
               note: str = "", at: str | None = None) -> None:
        """Records a clinician's score for an item, beside the robot's (which stays).

        Raises:
            UnknownSessionError: no such session, or the session has no such item.
            InvalidResultsError: the score is not an integer >= 0 the item can take.
        """
        with self._tx() as db:
            row = self._row(session_id)
            known = [r[0] for r in db.execute(
                "SELECT item FROM item_results WHERE session = ? ORDER BY ord", (session_id,))]
            if item not in known:
                raise UnknownSessionError(
                    f"session {session_id} has no item {item!r}"
                    + (f" (its items: {', '.join(known)})" if known else " (it has no results yet)"))
            self._check_score(row["protocol"], item, score, f"review of {item!r}")
            self.ensure_clinician(clinician)
            db.execute("INSERT INTO reviews(session, item, clinician, score, note, at) "
                       "VALUES (?, ?, ?, ?, ?, ?)",
                       (session_id, item, clinician, score, note, at or _now()))

    # ------------------------------------------------------------ notifications ---

    def notify(self, session_id: int, clinician: str, message: str, at: str) -> int:
        """Leaves a message about a session for a clinician; returns its id."""
        with self._tx() as db:
            self._row(session_id)
            self.ensure_clinician(clinician)
            cur = db.execute("INSERT INTO notifications(session, clinician, message, at) "
                             "VALUES (?, ?, ?, ?)", (session_id, clinician, message, at))
            return int(cur.lastrowid or 0)

    def notifications(self, clinician: str | None = None,
                      unread_only: bool = False) -> list[dict[str, Any]]:
        """The messages, oldest first; for one clinician and/or only the unread ones."""
        sql, args = "SELECT * FROM notifications WHERE 1", []
        if clinician is not None:
            sql, args = sql + " AND clinician = ?", [clinician]
        if unread_only:
            sql += " AND read = 0"
        return [{**dict(r), "read": bool(r["read"])}
                for r in self._db.execute(sql + " ORDER BY at, id", args)]

    def mark_read(self, notification_id: int) -> None:
        with self._tx() as db:
            db.execute("UPDATE notifications SET read = 1 WHERE id = ?", (notification_id,))

    # ------------------------------------------------------------------ reading ---

    def session(self, session_id: int) -> dict[str, Any]:
        """A session's results dict, with each item's reviews and final score.

        Each item gains ``reviewed_score`` (its latest review, or None),
        ``final_score`` (reviewed if any, else the robot's) and ``reviews``
        (oldest first); the session gains ``final_total``, the sum of the final scores.
        """
        row = self._row(session_id)
        stored: dict[str, Any] = json.loads(row["results_json"]) if row["results_json"] else {}
        out: dict[str, Any] = {**stored, **_summary_row(row)}
        out["patient_name"] = self._db.execute(
            "SELECT name FROM patients WHERE id = ?", (row["patient"],)).fetchone()[0]
        reviews: dict[str, list[dict[str, Any]]] = {}
        for r in self._db.execute("SELECT item, clinician, score, note, at FROM reviews "
                                  "WHERE session = ? ORDER BY id", (session_id,)):
            reviews.setdefault(r["item"], []).append({k: r[k] for k in r.keys() if k != "item"})
        items: dict[str, Any] = {}
        for r in self._db.execute('SELECT item, status, option, score, "by", who, tries FROM '
                                  "item_results WHERE session = ? ORDER BY ord", (session_id,)):
            its = reviews.get(r["item"], [])
            reviewed = its[-1]["score"] if its else None
            items[r["item"]] = {**stored.get("items", {}).get(r["item"], {}),
                                **{k: r[k] for k in r.keys() if k != "item"},
                                "reviewed_score": reviewed,
                                "final_score": reviewed if its else r["score"], "reviews": its}
        out["items"] = items
        finals = [it["final_score"] for it in items.values() if it["final_score"] is not None]
        out["final_total"] = sum(finals) if out["has_results"] else None
        return out

    def sessions(self, patient: str | None = None,
                 protocol: str | None = None) -> list[dict[str, Any]]:
        """Summary rows (no items), oldest first, optionally for one patient and/or protocol."""
        sql = (f"SELECT s.*, p.name AS patient_name,"
               f" (SELECT SUM(COALESCE({_LATEST_REVIEW}, i.score)) FROM item_results i"
               f"  WHERE i.session = s.id) AS final_sum,"
               f" (SELECT COUNT(DISTINCT r.item) FROM reviews r WHERE r.session = s.id) AS reviewed"
               f" FROM sessions s JOIN patients p ON p.id = s.patient WHERE 1")
        args: list[str] = []
        if patient is not None:
            sql, args = sql + " AND s.patient = ?", args + [patient]
        if protocol is not None:
            sql, args = sql + " AND s.protocol = ?", args + [protocol]
        return [{**_summary_row(r), "patient_name": r["patient_name"], "reviewed": r["reviewed"]}
                for r in self._db.execute(sql + " ORDER BY s.id", args)]

    def compare(self, a: int, b: int) -> dict[str, Any]:
        """Two sessions of one protocol side by side, on their final scores.

        Returns ``{"a": id, "b": id, "protocol", "items": {item: {"a", "b", "delta"}},
        "total": {"a", "b", "delta"}}``; ``delta`` is b - a (None when either is missing).
        """
        sa, sb = self.session(a), self.session(b)
        if sa["protocol"] != sb["protocol"]:
            raise StoreError(f"session {a} is {sa['protocol']} and session {b} is "
                             f"{sb['protocol']}: only sessions of one protocol compare")
        names = list(sa["items"]) + [n for n in sb["items"] if n not in sa["items"]]
        items = {}
        for n in names:
            x = sa["items"].get(n, {}).get("final_score")
            y = sb["items"].get(n, {}).get("final_score")
            items[n] = {"a": x, "b": y, "delta": _delta(x, y)}
        ta, tb = sa["final_total"], sb["final_total"]
        return {"a": a, "b": b, "protocol": sa["protocol"], "patients": [sa["patient"], sb["patient"]],
                "items": items, "total": {"a": ta, "b": tb, "delta": _delta(ta, tb),
                                          "max": sa.get("max_total")}}


def _delta(x: int | None, y: int | None) -> int | None:
    return None if x is None or y is None else y - x


def _summary(results: Mapping[str, Any], scores: list[int | None], review: int = 0) -> tuple[object, ...]:
    """total, max_total, answered, skipped, clinician_called, patient_lost; checked for agreement.
    ``review`` items (scored by the clinician, no score yet) are neither answered nor skipped."""
    answered = [s for s in scores if s is not None]
    derived = {"total": sum(answered), "answered": len(answered),
               "skipped": len(scores) - len(answered) - review}
    for key, value in derived.items():
        if results.get(key) is not None and results[key] != value:
            raise InvalidResultsError(f"results: '{key}' is {results[key]!r} but the items "
                                      f"make {value}")
    max_total = results.get("max_total")
    if max_total is not None and (not _is_int(max_total) or max_total < derived["total"]):
        raise InvalidResultsError(f"results: 'max_total' {max_total!r} is below the total")
    lost = results.get("patient_lost", 0)
    if not _is_int(lost) or lost < 0:
        raise InvalidResultsError(f"results: 'patient_lost' must be a count >= 0, not {lost!r}")
    return (derived["total"], max_total, derived["answered"], derived["skipped"],
            int(bool(results.get("clinician_called", False))), lost)


def _summary_row(row: sqlite3.Row) -> dict[str, Any]:
    """A ``sessions`` row as the dict the API returns (booleans as bool, final_total)."""
    out = {k: row[k] for k in row.keys()
           if k not in ("results_json", "final_sum", "patient_name", "reviewed")}
    if out["clinician_called"] is not None:
        out["clinician_called"] = bool(out["clinician_called"])
    has_results = row["results_json"] is not None
    if "final_sum" in row.keys():
        out["final_total"] = int(row["final_sum"] or 0) if has_results else None
    out["has_results"] = has_results
    if has_results:  # a timed test's result is a time, kept in its results
        walk = json.loads(row["results_json"]).get("walk_s")
        if walk is not None:
            out["walk_s"] = walk
    return out
