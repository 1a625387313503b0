"""A :class:`~clarc.dist.transport.Transport` over Zenoh, in peer mode, loopback-only by default.

Every process of a session opens one :class:`ZenohTransport`. Nothing is
discovered by multicast: a peer listens on the endpoints it is given
(``tcp/127.0.0.1:<free port>`` when none are) and connects to the endpoints
it is given, so nothing leaves the machine unless the user passes
``--listen``/``--connect`` values such as ``tcp/0.0.0.0:7447``.

Gossip stays on with ``multihop`` off: a peer tells the peers it is
connected to where its other neighbours listen, so agents that all connect to
the session process also reach one another directly (Zenoh's peers do not
forward each other's traffic). Gossip only passes on the endpoints peers
listen on, so with the defaults it only ever names 127.0.0.1.

Example:
    >>> from clarc.dist.zenoh_transport import ZenohTransport
    >>> a = ZenohTransport()
    >>> a.endpoint.startswith("tcp/127.0.0.1:")
    True
    >>> b = ZenohTransport(connect=[a.endpoint])
    >>> b.close(); a.close()
"""

from __future__ import annotations

import json
import logging
import re
import socket
import threading
from typing import Any, Callable

from clarc.dist.transport import TransportError, Unsubscribe

try:
    import zenoh
except ImportError:  # pragma: no cover - eclipse-zenoh is a dependency; explained, not a crash
    zenoh = None

log = logging.getLogger("clarc.dist")

CONNECT_TIMEOUT = 5.0
"""Seconds to wait for every ``connect`` endpoint before giving up."""

_ENDPOINT = re.compile(r"^(?P<proto>[a-z][a-z0-9-]*)/(?P<addr>[^?#]+)(?P<rest>[?#].*)?$")
_HOST_PORT = re.compile(r"^(?P<host>\[[0-9A-Fa-f:.]+\]|[^:\[\]]+):(?P<port>[0-9]{1,5})$")
_IP_PROTOCOLS = {"tcp", "udp", "tls", "quic", "ws"}
_ZENOH_LOCATION = re.compile(r" at /\S+\.rs:\d+\.?")


class EndpointError(TransportError, ValueError):
    """An endpoint string is malformed: ``<protocol>/<host>:<port>``, e.g. ``tcp/127.0.0.1:7447``."""


def check_endpoint(endpoint: str) -> str:
    """``endpoint`` if it reads as a Zenoh endpoint, else :class:`EndpointError` saying why.

    >>> check_endpoint("tcp/0.0.0.0:7447")
    'tcp/0.0.0.0:7447'
    >>> check_endpoint("localhost:7447")
    Traceback (most recent call last):
    ...
    clarc.dist.zenoh_transport.EndpointError: bad endpoint 'localhost:7447': write <protocol>/<host>:<port>, e.g. tcp/127.0.0.1:7447
    """
    hint = "write <protocol>/<host>:<port>, e.g. tcp/127.0.0.1:7447"
    m = _ENDPOINT.match(endpoint) if isinstance(endpoint, str) else None
    if m is None:
        raise EndpointError(f"bad endpoint {str(endpoint)[:80]!r}: {hint}")
    if m["proto"] in _IP_PROTOCOLS:
        hp = _HOST_PORT.match(m["addr"])
        if hp is None:
            raise EndpointError(f"bad endpoint {endpoint[:80]!r}: no <host>:<port>; {hint}")
        if int(hp["port"]) > 65535:
            raise EndpointError(f"bad endpoint {endpoint[:80]!r}: port {hp['port']} is above 65535")
    return endpoint


def _free_port(host: str) -> int:
    """A TCP port free on ``host`` right now (the OS's choice)."""
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    with socket.socket(family, socket.SOCK_STREAM) as s:
        s.bind((host.strip("[]"), 0))
        return int(s.getsockname()[1])


def _with_port(endpoint: str) -> str:
    """``endpoint`` with a port 0 replaced by a free port, so that :attr:`ZenohTransport.endpoint`
    names the port really listened on (Zenoh does not report it without its admin space)."""
    m = _ENDPOINT.match(endpoint)
    hp = _HOST_PORT.match(m["addr"]) if m and m["proto"] == "tcp" else None
    if hp is None or int(hp["port"]) != 0:
        return endpoint
    return f"tcp/{hp['host']}:{_free_port(hp['host'])}{m['rest'] or ''}"  # type: ignore[index]


def _zenoh_message(e: BaseException) -> str:
    """Zenoh's error text without the Rust source locations it appends."""
    return _ZENOH_LOCATION.sub("", str(e)).strip()


def make_config(listen: list[str], connect: list[str], connect_timeout: float = CONNECT_TIMEOUT) -> Any:
    """The ``zenoh.Config`` of a peer: these endpoints only, no multicast scouting.

    ``connect`` endpoints must all be reachable within ``connect_timeout``
    seconds, else opening the session fails (``exit_on_failure``).
    """
    config = zenoh.Config()
    config.insert_json5("mode", '"peer"')
    config.insert_json5("scouting/multicast/enabled", "false")
    config.insert_json5("scouting/gossip/enabled", "true")
    config.insert_json5("scouting/gossip/multihop", "false")
    config.insert_json5("listen/endpoints", json.dumps(listen))
    config.insert_json5("connect/endpoints", json.dumps(connect))
    config.insert_json5("connect/timeout_ms", json.dumps({"peer": int(connect_timeout * 1000)}))
    config.insert_json5("connect/exit_on_failure", '{"peer": true}')
    return config


class ZenohTransport:
    """A Zenoh peer session for one process of a distributed CLARC session.

    Args:
        listen: endpoints to listen on; default ``["tcp/127.0.0.1:0"]`` (a free
            port on loopback). A port 0 on tcp is replaced by a free port.
        connect: endpoints of peers to connect to (each must answer within
            ``connect_timeout`` seconds).
        connect_timeout: seconds to wait for the ``connect`` endpoints.

    Raises:
        EndpointError: an endpoint string is malformed.
        TransportError: a ``connect`` endpoint cannot be reached, or a
            ``listen`` endpoint cannot be bound.

    Callbacks run on Zenoh's threads; one that raises is logged on the
    ``clarc.dist`` logger and the transport goes on.
    """

    def __init__(self, listen: list[str] | None = None, connect: list[str] | None = None,
                 connect_timeout: float = CONNECT_TIMEOUT) -> None:
        if zenoh is None:
            raise TransportError("the distributed DSR needs eclipse-zenoh: pip install eclipse-zenoh")
        listen = ["tcp/127.0.0.1:0"] if listen is None else list(listen)
        connect = [] if connect is None else list(connect)
        for ep in listen + connect:
            check_endpoint(ep)
        self.listen: list[str] = [_with_port(ep) for ep in listen]
        self.connect: list[str] = connect
        self.config = make_config(self.listen, self.connect, connect_timeout)
        try:
            self._session = zenoh.open(self.config)
        except zenoh.ZError as e:
            raise self._open_error(e) from None
        self._lock = threading.Lock()
        self._closed = False
        self._publishers: dict[str, Any] = {}
        self._declared: dict[int, Any] = {}  # id -> subscriber, queryable or token, undeclared on close

    @property
    def endpoint(self) -> str | None:
        """The first endpoint this peer listens on: what other peers pass as ``connect``."""
        return self.listen[0] if self.listen else None

    def _open_error(self, e: BaseException) -> TransportError:
        text = _zenoh_message(e)
        if self.connect and "Unable to connect" in text:
            eps = ", ".join(self.connect)
            return TransportError(f"cannot reach {eps}: {text}; check the address and that the "
                                  f"session's process runs there")
        if self.listen and ("listen" in text.lower() or "bind" in text.lower() or "in use" in text):
            return TransportError(f"cannot listen on {', '.join(self.listen)}: {text}; is the "
                                  f"address this machine's and the port free?")
        return TransportError(f"cannot open a Zenoh session (listen {self.listen}, connect "
                              f"{self.connect}): {text}")

    # ----------------------------------------------------------- helpers ---

    def _check_open(self) -> None:
        if self._closed:
            raise TransportError("this transport is closed")

    def _keep(self, entity: Any) -> Unsubscribe:
        """Remember ``entity`` for :meth:`close`; the returned function undeclares it once."""
        with self._lock:
            self._declared[id(entity)] = entity

        def undeclare() -> None:
            with self._lock:
                if self._declared.pop(id(entity), None) is None:
                    return
            try:
                entity.undeclare()
            except zenoh.ZError as e:  # the session was closed meanwhile: nothing left to undeclare
                log.debug("undeclare after close: %s", _zenoh_message(e))

        return undeclare

    @staticmethod
    def _guard(what: str, fn: Callable[..., None]) -> Callable[..., None]:
        """``fn`` with its exceptions logged: an exception must not reach Zenoh's thread."""
        def guarded(*args: Any) -> None:
            try:
                fn(*args)
            except Exception:
                log.exception("%s raised; the transport goes on", what)
        return guarded

    # ---------------------------------------------------------- pub/sub ---

    def publish(self, key: str, payload: bytes) -> None:
        """Send ``payload`` to every subscriber of ``key``, reliably and in order
        (congestion blocks the publisher rather than dropping)."""
        self._check_open()
        pub = self._publishers.get(key)
        if pub is None:
            try:
                # not express: batching costs no latency on an idle link, and 4x throughput in bursts
                pub = self._session.declare_publisher(key, congestion_control=zenoh.CongestionControl.BLOCK)
            except zenoh.ZError as e:
                raise ValueError(f"bad key {key!r}: {_zenoh_message(e)}") from None
            with self._lock:
                pub = self._publishers.setdefault(key, pub)
        pub.put(bytes(payload))

    def subscribe(self, key_expr: str, callback: Callable[[str, bytes], None]) -> Unsubscribe:
        """``callback(key, payload)`` for every publication matching ``key_expr``."""
        self._check_open()
        cb = self._guard(f"subscriber of {key_expr}", callback)

        def on_sample(sample: Any) -> None:
            cb(str(sample.key_expr), sample.payload.to_bytes())

        try:
            sub = self._session.declare_subscriber(key_expr, on_sample)
        except zenoh.ZError as e:
            raise ValueError(f"bad key expression {key_expr!r}: {_zenoh_message(e)}") from None
        return self._keep(sub)

    # ---------------------------------------------------------- queries ---

    def serve(self, key: str, handler: Callable[[str, bytes], bytes | None]) -> Unsubscribe:
        """Answer queries on ``key``: ``handler(query's key expression, request) -> reply``.

        A handler that raises is logged and answers an error reply (the
        querier skips it rather than waiting for its timeout)."""
        self._check_open()

        def on_query(query: Any) -> None:
            with query:  # drops the query when done, so the querier need not wait for its timeout
                request = query.payload.to_bytes() if query.payload is not None else b""
                try:
                    reply = handler(str(query.key_expr), request)
                except Exception as e:
                    log.exception("handler of %s raised; error reply sent", key)
                    query.reply_err(f"{type(e).__name__}: {e}".encode())
                    return
                if reply is not None:
                    # A queryable on a wildcard (history/*) answers on the key asked for.
                    query.reply(key if "*" not in key else str(query.key_expr), bytes(reply))

        try:
            queryable = self._session.declare_queryable(key, self._guard(f"queryable {key}", on_query))
        except zenoh.ZError as e:
            raise ValueError(f"bad key {key!r}: {_zenoh_message(e)}") from None
        return self._keep(queryable)

    def query(self, key_expr: str, payload: bytes = b"", timeout: float = 2.0) -> list[bytes]:
        """The replies of every queryable matching ``key_expr`` within ``timeout`` seconds
        (returns as soon as every queryable has answered). Error replies are logged and left out."""
        self._check_open()
        try:
            replies = self._session.get(
                key_expr, payload=bytes(payload), timeout=timeout,
                target=zenoh.QueryTarget.ALL, consolidation=zenoh.ConsolidationMode.NONE)
        except zenoh.ZError as e:
            raise ValueError(f"bad key expression {key_expr!r}: {_zenoh_message(e)}") from None
        out: list[bytes] = []
        for reply in replies:
            if reply.ok is not None:
                out.append(reply.ok.payload.to_bytes())
            else:
                err = reply.err
                text = err.payload.to_bytes().decode(errors="replace") if err is not None else "?"
                log.warning("query %s: error reply: %s", key_expr, text)
        return out

    # ------------------------------------------------------- liveliness ---

    def declare_alive(self, key: str) -> Unsubscribe:
        """Declare a liveliness token on ``key``; it goes when undeclared, closed, or the process dies."""
        self._check_open()
        try:
            token = self._session.liveliness().declare_token(key)
        except zenoh.ZError as e:
            raise ValueError(f"bad key {key!r}: {_zenoh_message(e)}") from None
        return self._keep(token)

    def watch_alive(self, key_expr: str, callback: Callable[[str, bool], None]) -> Unsubscribe:
        """``callback(key, alive)`` when a token matching ``key_expr`` appears (True) or goes
        (False); tokens alive when the watch starts are reported at once."""
        self._check_open()
        cb = self._guard(f"liveliness watcher of {key_expr}", callback)

        def on_sample(sample: Any) -> None:
            cb(str(sample.key_expr), sample.kind == zenoh.SampleKind.PUT)

        try:
            sub = self._session.liveliness().declare_subscriber(key_expr, on_sample, history=True)
        except zenoh.ZError as e:
            raise ValueError(f"bad key expression {key_expr!r}: {_zenoh_message(e)}") from None
        return self._keep(sub)

    # ------------------------------------------------------------ close ---

    def close(self) -> None:
        """Undeclare everything and close the session (its tokens vanish for the others); idempotent."""
        with self._lock:
            if self._closed:
                return
            self._closed = True
            declared = list(self._declared.values())
            self._declared.clear()
            publishers = list(self._publishers.values())
            self._publishers.clear()
        for entity in declared + publishers:
            try:
                entity.undeclare()
            except zenoh.ZError as e:
                log.debug("undeclare on close: %s", _zenoh_message(e))
        self._session.close()

    def __enter__(self) -> ZenohTransport:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __repr__(self) -> str:
        state = "closed" if self._closed else "open"
        return f"ZenohTransport(listen={self.listen}, connect={self.connect}, {state})"
