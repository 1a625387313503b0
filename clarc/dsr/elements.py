"""The text form of graph elements, shared by snapshots, grammars and tests.

An edge is written ``src -label-> dst``, optionally followed by a flow
mapping of attributes (``{text: "Hello", k: 3}``) and optionally negated
with a leading ``!``. A node with attributes is written ``name {k: v}``.
Values are YAML flow values; grammars may use ``$var`` in them.

>>> split_element("world -RT-> robot {translation: [0, 0, 0]}").label
'RT'
>>> format_flow({"text": "Do you need help to eat?", "k": 3, "n": 4})  # YAML 1.1 reads n as false
'{text: "Do you need help to eat?", k: 3, "n": 4}'
"""

from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass
from typing import Any

import numpy as np

_NAME = r"""[^\s{}\[\],'"#!-][^\s{}\[\],'"#]*"""
_EDGE_RE = re.compile(
    rf"^\s*(?P<neg>!)?\s*(?P<src>{_NAME})\s+-(?P<label>[^\s>-][^\s>]*?)->\s+(?P<dst>{_NAME})"
    r"\s*(?P<attrs>\{.*\})?\s*$", re.S)
_NODE_RE = re.compile(rf"^\s*(?P<neg>!)?\s*(?P<name>{_NAME})\s*(?P<attrs>\{{.*\}})\s*$", re.S)
_PLAIN_STR = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*\Z")
_YAML_WORDS = {"true", "false", "yes", "no", "on", "off", "null", "y", "n"}


@dataclass(frozen=True)
class ElementText:
    """The parts of an element string, before its attributes are parsed.

    ``attrs_offset`` is the 0-based index of ``attrs`` (the ``{``) in the text.
    """

    negated: bool
    kind: str  # "edge" or "node"
    src: str  # the node's name for a node element
    label: str
    dst: str
    attrs: str
    attrs_offset: int


def split_element(text: str) -> ElementText | None:
    """Split an element string; ``None`` when it is not one."""
    m = _EDGE_RE.match(text)
    if m:
        return ElementText(bool(m.group("neg")), "edge", m.group("src"), m.group("label"),
                           m.group("dst"), m.group("attrs") or "",
                           m.start("attrs") if m.group("attrs") else len(text))
    m = _NODE_RE.match(text)
    if m:
        return ElementText(bool(m.group("neg")), "node", m.group("name"), "", "",
                           m.group("attrs"), m.start("attrs"))
    return None


def format_scalar(value: Any) -> str:
    """A value as YAML flow text that :mod:`clarc.dsr.source` reads back exactly."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return ".nan"
        if math.isinf(value):
            return ".inf" if value > 0 else "-.inf"
        text = repr(value)
        # YAML 1.1 (PyYAML) reads "1e-05" as a string: it needs a dot and a signed exponent.
        if "e" in text and "." not in text.split("e")[0]:
            mant, exp = text.split("e")
            text = f"{mant}.0e{exp}"
        if "e" in text and text.split("e")[1][0] not in "+-":
            mant, exp = text.split("e")
            text = f"{mant}e+{exp}"
        return text
    if isinstance(value, str):
        return quote_string(value)
    if isinstance(value, np.ndarray):
        shape = f", shape: {format_scalar(list(value.shape))}" if value.size == 0 else ""
        return f"!array {{dtype: {value.dtype}{shape}, data: {format_scalar(value.tolist())}}}"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(format_scalar(v) for v in value) + "]"
    raise TypeError(f"cannot write a value of type {type(value).__name__}")


# Characters YAML does not accept literally, or reads as line breaks: escaped.
_YAML_UNSAFE = re.compile("[\x7f-\x9f\u2028\u2029\ufeff\ufffe\uffff\ud800-\udfff]")


def yaml_safe(text: str) -> str:
    """JSON text with the characters YAML cannot hold literally escaped."""
    return _YAML_UNSAFE.sub(lambda m: f"\\u{ord(m.group()):04x}", text)


def quote_string(value: str) -> str:
    """A double-quoted string that both JSON and YAML read back exactly."""
    return yaml_safe(json.dumps(value, ensure_ascii=False))


def format_key(key: str) -> str:
    """A mapping key, quoted only when it must be."""
    if _PLAIN_STR.match(key) and key.lower() not in _YAML_WORDS:
        return key
    return quote_string(key)


def format_flow(attrs: dict[str, Any]) -> str:
    """A flow mapping ``{k: v, ...}`` in the given key order."""
    return "{" + ", ".join(f"{format_key(k)}: {format_scalar(v)}" for k, v in attrs.items()) + "}"


def format_edge(src: str, label: str, dst: str, attrs: dict[str, Any] | None = None) -> str:
    text = f"{src} -{label}-> {dst}"
    return f"{text} {format_flow(attrs)}" if attrs else text
