"""Working memory elements and their fields: keys, index getters, binders (see :mod:`clarc.rete.network`)."""

from __future__ import annotations

import functools
import operator
from types import MappingProxyType
from typing import Any, Callable, Mapping

WME = Any  # Node | Edge
Key = Any  # node name | edge key
MISSING = object()
_NONE: list[Any] = []  # no alpha memory (never changed)
_NO_WME_READS: Mapping[int, frozenset[str] | None] = MappingProxyType({})  # reads no element

FieldSpec = tuple[str, ...]  # WME fields making an index key: "name", "src", "dst", "@attr"


def wme_key(w: WME) -> Key:
    return w.wkey  # precomputed by Node / Edge


def freeze(v: Any) -> Any:
    """A hashable, comparable stand-in for an attribute value (join keys, match keys)."""
    t = type(v)
    if t is str or t is int or v is None:
        return v
    if t is float:
        return ("nan",) if v != v else v  # NaN equals NaN in the DSR (values.equal)
    if t is bool:
        return ("bool", v)  # True == 1 in Python, not in the DSR
    if isinstance(v, list):
        return tuple(freeze(x) for x in v)
    if hasattr(v, "tobytes") and hasattr(v, "dtype"):
        return ("ndarray", str(v.dtype), v.shape, v.tobytes())
    if isinstance(v, bool):
        return ("bool", v)
    if isinstance(v, float) and v != v:
        return ("nan",)
    return v


def _attr_key(k: str) -> Callable[[WME], Any]:
    return lambda w: freeze(w.attrs.get(k, MISSING))


# Join keys. A WME field spec holds "src", "dst", "name" or "@attr" (an
# attribute's value, frozen); a token spec holds positions in token.values,
# ~i for a position whose value must be frozen (an attribute variable). Both
# sides of one join make the same kind of key: the value for one field, a
# tuple for several.
@functools.lru_cache(maxsize=None)
def right_getter(spec: FieldSpec) -> Callable[[WME], Any]:
    if not spec:
        return lambda w: ()
    if not any(f.startswith("@") for f in spec):
        return operator.attrgetter(*spec)
    parts = [_attr_key(f[1:]) if f.startswith("@") else operator.attrgetter(f) for f in spec]
    if len(parts) == 1:
        return parts[0]
    if len(parts) == 2:
        a, b = parts
        return lambda w: (a(w), b(w))
    return lambda w: tuple(p(w) for p in parts)


@functools.lru_cache(maxsize=None)
def left_getter(spec: tuple[int, ...]) -> Callable[[tuple[Any, ...]], Any]:
    if not spec:
        return lambda values: ()
    if all(i >= 0 for i in spec):
        return operator.itemgetter(*spec)
    if len(spec) == 1:
        j = ~spec[0]
        return lambda values: freeze(values[j])
    return lambda values: tuple(values[i] if i >= 0 else freeze(values[~i]) for i in spec)


def binder(spec: FieldSpec) -> Callable[[WME], tuple[Any, ...] | None]:
    """``wme -> the values it binds`` for fields and ``@attr``s (``None``: an attribute is missing)."""
    fields = tuple(f for f in spec if not f.startswith("@"))
    attrs = tuple(f[1:] for f in spec if f.startswith("@"))
    if spec == fields:
        if not fields:
            return lambda w: ()
        if len(fields) == 1:
            one = operator.attrgetter(fields[0])
            return lambda w: (one(w),)
        return operator.attrgetter(*fields)  # already a tuple
    if spec == fields + tuple("@" + a for a in attrs) and len(attrs) == 1 and len(fields) <= 2:
        k = attrs[0]
        if not fields:
            def bind_attr(w: WME) -> tuple[Any, ...] | None:
                v = w.attrs.get(k, MISSING)
                return None if v is MISSING else (v,)
            return bind_attr
        if len(fields) == 1:
            f0 = operator.attrgetter(fields[0])

            def bind_field_attr(w: WME) -> tuple[Any, ...] | None:
                v = w.attrs.get(k, MISSING)
                return None if v is MISSING else (f0(w), v)
            return bind_field_attr
        f01 = operator.attrgetter(*fields)

        def bind_fields_attr(w: WME) -> tuple[Any, ...] | None:
            v = w.attrs.get(k, MISSING)
            return None if v is MISSING else f01(w) + (v,)
        return bind_fields_attr

    def bind(w: WME) -> tuple[Any, ...] | None:
        a = w.attrs
        out = []
        for f in spec:
            if f.startswith("@"):
                v = a.get(f[1:], MISSING)
                if v is MISSING:
                    return None
            else:
                v = getattr(w, f)
            out.append(v)
        return tuple(out)
    return bind


def distinct_test(positions: tuple[int, ...], fresh: tuple[int, ...]
                  ) -> Callable[[tuple[Any, ...], tuple[Any, ...]], bool]:
    """Injectivity: ``(token values, new values) -> True`` unless a newly bound node
    (``new[j]`` for ``j`` in ``fresh``) is one the token binds already (at ``positions``)."""
    if len(positions) == 1:
        p = positions[0]
        if len(fresh) == 1:
            j = fresh[0]
            return lambda vals, new: new[j] != vals[p]
        return lambda vals, new: all(new[j] != vals[p] for j in fresh)
    bound = operator.itemgetter(*positions)
    if len(fresh) == 1:
        j = fresh[0]
        return lambda vals, new: new[j] not in bound(vals)

    def ok(vals: tuple[Any, ...], new: tuple[Any, ...]) -> bool:
        b = bound(vals)
        for j in fresh:
            if new[j] in b:
                return False
        return True
    return ok


def changed_attrs(old: Mapping[str, Any], new: Mapping[str, Any]) -> set[str]:
    """The attributes whose value is not the same object in ``old`` and ``new``
    (an equal value in a new object counts as changed: the caller errs on the safe side)."""
    out = set()
    kept = 0
    for k, v in old.items():
        if new.get(k, MISSING) is v:
            kept += 1
        else:
            out.add(k)
    if kept + len(out) != len(new) or out:  # new may have attributes old has not
        for k in new:
            if k not in old:
                out.add(k)
    return out
