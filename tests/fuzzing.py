"""Hostile variants of the shipped input files, as hypothesis strategies (tests/test_fuzz_inputs.py).

A variant is the original file with one or a few mutations: in its YAML structure (a value replaced by another
type or a hostile number, a key deleted or renamed, a value nested deeply, an item repeated) or in its text
(truncated, bytes inserted that are not UTF-8 or are control characters, a line deleted, repeated or indented
otherwise, a number token replaced, the file re-encoded). OWL maps get the text mutations and their own
(an attribute's value, a closing tag dropped, a number in a literal replaced).
"""
from __future__ import annotations

import re
from typing import Any, Callable

import yaml
from hypothesis import strategies as st

HOSTILE_NUMBERS = [0, -1, 1, -0.0, 1e308, -1e308, 1e-320, float("nan"), float("inf"), float("-inf"), 2**64,
                   -(2**63), 10**400, 0.5, 123456789]
HOSTILE_NUMBER_TEXT = [".nan", ".inf", "-.inf", "1e999", "-1e999", "NaN", "nan", "inf", "0x1F", "0o17", "1_000",
                       "12:30:00", "~", "null", "1e-400", "-0", "00012", "1.2.3", "+", "--1", "1e", "true",
                       "9" * 400, "0.000000000000000000000000000001"]
HOSTILE_TEXT = ["", " ", "\t", "é", "☃", "\u202e", "../no/such/dir/file", "x" * 5000, "null",
                "'", '"', "{", "[", "&anchor", "*alias", "!!python/object:os.system", "- -", ": :", "%", "#"]
HOSTILE_BYTES = [b"\xff", b"\xfe\xff", b"\xef\xbb\xbf", b"\x00", b"\x1b[31m", b"\t", b"\r", b"\x85", b"\xc3",
                 b"\xed\xa0\x80", b"\xe2\x80\xa8", b"\n\n\n", b"\\", b"&", b"<", b"]]>", b"<!--"]
MAX_NESTING = 3000  # beyond any recursion limit of a reader that recurses once per level

Draw = Callable[[st.SearchStrategy], Any]


def hostile_value(max_depth: int = 3) -> st.SearchStrategy:
    """A value of any YAML type, hostile numbers and strings first among them."""
    scalars = st.one_of(st.sampled_from(HOSTILE_NUMBERS), st.sampled_from(HOSTILE_TEXT), st.none(), st.booleans(),
                        st.integers(), st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=20))
    return st.recursive(scalars, lambda inner: st.one_of(st.lists(inner, max_size=4),
                                                         st.dictionaries(st.text(max_size=8), inner, max_size=4)),
                        max_leaves=8)


def _paths(node: Any, prefix: tuple = ()) -> list[tuple]:
    """Every path (keys and indices) to a node of a parsed document, the root first."""
    found = [prefix]
    if isinstance(node, dict):
        for key, value in node.items():
            found += _paths(value, (*prefix, key))
    elif isinstance(node, list):
        for index, value in enumerate(node):
            found += _paths(value, (*prefix, index))
    return found


def _parent(doc: Any, path: tuple) -> Any:
    for step in path[:-1]:
        doc = doc[step]
    return doc


def _mutate_structure(doc: Any, draw: Draw) -> Any:
    """One structural change to a parsed document (a copy is not needed: the caller parsed it afresh)."""
    paths = [path for path in _paths(doc) if path]
    if not paths:
        return draw(hostile_value())
    path = draw(st.sampled_from(paths))
    parent, last = _parent(doc, path), path[-1]
    action = draw(st.sampled_from(["replace", "replace", "delete", "rename", "nest", "repeat", "number"]))
    if action == "replace":
        parent[last] = draw(hostile_value())
    elif action == "number":
        parent[last] = draw(st.sampled_from(HOSTILE_NUMBERS))
    elif action == "delete":
        del parent[last]
    elif action == "rename" and isinstance(parent, dict):
        parent[draw(st.one_of(st.sampled_from(HOSTILE_TEXT), st.text(max_size=10)))] = parent.pop(last)
    elif action == "nest":
        value = parent[last]
        for _ in range(draw(st.integers(1, 40))):
            value = draw(st.sampled_from([[value], {"k": value}]))
        parent[last] = value
    elif action == "repeat" and isinstance(parent, list):
        parent.insert(last, parent[last])
    return doc


def yaml_structure_variant(text: str, draw: Draw) -> bytes:
    doc = yaml.safe_load(text)
    for _ in range(draw(st.integers(1, 3))):
        doc = _mutate_structure(doc, draw)
    return yaml.safe_dump(doc, sort_keys=False, allow_unicode=True, width=120).encode("utf-8")


NUMBER = re.compile(rb"-?\d+(\.\d+)?(e-?\d+)?")
ATTRIBUTE = re.compile(rb'="([^"]*)"')
CLOSING_TAG = re.compile(rb"</[^>]+>")


def _replace_match(data: bytes, pattern: re.Pattern, draw: Draw, replacements: st.SearchStrategy) -> bytes:
    matches = list(pattern.finditer(data))
    if not matches:
        return data
    match = matches[draw(st.integers(0, len(matches) - 1))]
    group = 1 if pattern.groups and match.group(1) is not None and pattern is ATTRIBUTE else 0
    start, end = match.span(group)
    return data[:start] + draw(replacements) + data[end:]


def _line_change(data: bytes, draw: Draw) -> bytes:
    lines = data.split(b"\n")
    index = draw(st.integers(0, len(lines) - 1))
    action = draw(st.sampled_from(["delete", "repeat", "indent", "dedent"]))
    if action == "delete":
        del lines[index]
    elif action == "repeat":
        lines.insert(index, lines[index])
    elif action == "indent":
        lines[index] = b" " * draw(st.integers(1, 7)) + lines[index]
    else:
        lines[index] = lines[index].lstrip()
    return b"\n".join(lines)


def text_variant(data: bytes, draw: Draw, xml: bool = False) -> bytes:
    """One to three text mutations of a file's bytes."""
    encoded = st.sampled_from(HOSTILE_NUMBER_TEXT).map(str.encode)
    actions = ["truncate", "insert", "line", "number", "encoding", "nesting"] + (["attribute", "untag"] if xml else [])
    for _ in range(draw(st.integers(1, 3))):
        action = draw(st.sampled_from(actions))
        if action == "truncate":
            data = data[:draw(st.integers(0, len(data)))]
        elif action == "insert":
            at = draw(st.integers(0, len(data)))
            data = data[:at] + draw(st.one_of(st.sampled_from(HOSTILE_BYTES), st.binary(min_size=1, max_size=4))) + data[at:]
        elif action == "line":
            data = _line_change(data, draw)
        elif action == "number":
            data = _replace_match(data, NUMBER, draw, encoded)
        elif action == "encoding":
            data = data.decode("utf-8", errors="replace").encode(draw(st.sampled_from(["utf-16", "utf-32", "latin-1"])),
                                                                 errors="replace")
        elif action == "nesting":
            depth = draw(st.integers(100, MAX_NESTING))
            at = draw(st.integers(0, len(data)))
            opening, closing = (b"<a>", b"</a>") if xml else (b"[", b"]")
            data = data[:at] + opening * depth + closing * depth + data[at:]
        elif action == "attribute":
            data = _replace_match(data, ATTRIBUTE, draw, st.one_of(encoded, st.sampled_from(HOSTILE_TEXT).map(str.encode)))
        elif action == "untag":
            data = _replace_match(data, CLOSING_TAG, draw, st.just(b""))
    return data


def yaml_variant(text: str, draw: Draw) -> bytes:
    """A variant of a YAML file: a structural change (half the time) or a text change."""
    if draw(st.booleans()):
        return yaml_structure_variant(text, draw)
    return text_variant(text.encode("utf-8"), draw)
