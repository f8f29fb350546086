"""Reading the project's text inputs strictly: UTF-8 or a clear error, and YAML mappings without duplicate keys;
buildings and scenarios through one line-aware YAML reader (LineLoader, load_yaml), so that both have the same
boolean rules, refuse a repeated key the same way and name the line of whatever they refuse.

Every loader (building, scenario, terms, truth, commonsense CSV) reads through these, so a file saved in
another encoding is reported with the line of its first bad byte instead of a UnicodeDecodeError
traceback, and a key written twice is refused instead of the last one silently winning.
"""
from __future__ import annotations

import math
import re
from pathlib import Path
from typing import TYPE_CHECKING, Any

import yaml


class NotUtf8Error(ValueError):
    """A file that is not UTF-8 text; `line` is the line of the first byte that does not decode."""

    def __init__(self, reason: str, line: int):
        super().__init__(reason)
        self.line = line


def decode_utf8(data: bytes) -> str:
    """The text of `data`, or NotUtf8Error naming the first bad byte and its line."""
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as error:
        line = data.count(b"\n", 0, error.start) + 1
        raise NotUtf8Error(f"not UTF-8 text (byte 0x{data[error.start]:02x} on line {line})", line) from None


def read_utf8(path: Path) -> str:
    """The file's text; OSError as from open(), NotUtf8Error for bytes that are not UTF-8."""
    return decode_utf8(Path(path).read_bytes())


def finite_number(value: Any) -> float | None:
    """`value` as a finite float, or None: not a number (a boolean is none), NaN, infinite, or an integer too
    large for a float (YAML reads 1e999 as infinity but 1000...0 as an int that float() cannot hold)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return None
    try:
        number = float(value)
    except OverflowError:
        return None
    return number if math.isfinite(number) else None


def duplicate_key(node: yaml.MappingNode) -> tuple[str, int, yaml.Mark] | None:
    """The first key a YAML mapping repeats: the key, the line (1-based) of its first use, the mark of the repeat."""
    first_line: dict[Any, int] = {}
    for key_node, _ in node.value:
        if not isinstance(key_node, yaml.ScalarNode) or key_node.tag == "tag:yaml.org,2002:merge":
            continue
        if key_node.value in first_line:
            return key_node.value, first_line[key_node.value], key_node.start_mark
        first_line[key_node.value] = key_node.start_mark.line + 1
    return None


def check_unique_keys(node: yaml.MappingNode) -> None:
    """Raise a marked YAML error (at the repeated key) when the mapping repeats a key."""
    repeated = duplicate_key(node)
    if repeated is not None:
        key, first, mark = repeated
        raise yaml.constructor.ConstructorError(None, None, f"duplicate key '{key}' (first on line {first})", mark)


def check_unique_keys_deep(node: yaml.Node) -> None:
    """check_unique_keys on every mapping of a composed document (for readers that never construct it)."""
    if isinstance(node, yaml.MappingNode):
        check_unique_keys(node)
        for key_node, value_node in node.value:
            check_unique_keys_deep(key_node)
            check_unique_keys_deep(value_node)
    elif isinstance(node, yaml.SequenceNode):
        for item in node.value:
            check_unique_keys_deep(item)


class UniqueKeyLoader(yaml.SafeLoader):
    """yaml.SafeLoader that refuses a mapping with a repeated key."""

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict:
        check_unique_keys(node)
        return super().construct_mapping(node, deep=deep)


class LineMap(dict):
    """A YAML mapping that remembers the line (1-based) it starts on and the line of each of its keys."""

    line: int = 0
    lines: dict[Any, int]


class LineList(list):
    """A YAML sequence that remembers the line it starts on and the line of each item."""

    line: int = 0
    lines: list[int]


if TYPE_CHECKING:
    from yaml import SafeLoader as _SafeLoader
else:
    _SafeLoader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)  # libyaml where present: 3x faster


class LineLoader(_SafeLoader):
    """The one YAML reader of buildings and scenarios: safe, YAML 1.2 booleans (only true/false: `on: table`
    and a room named `no` stay strings, as YAML 1.1 would not have them), a key given twice refused at its
    line, and every mapping and sequence a LineMap or LineList."""

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> LineMap:
        check_unique_keys(node)
        result = LineMap(super().construct_mapping(node, deep=True))
        result.line = node.start_mark.line + 1
        result.lines = {key_node.value: key_node.start_mark.line + 1 for key_node, _ in node.value}
        return result

    def construct_sequence(self, node: yaml.SequenceNode, deep: bool = False) -> LineList:
        result = LineList(super().construct_sequence(node, deep=True))
        result.line = node.start_mark.line + 1
        result.lines = [item.start_mark.line + 1 for item in node.value]
        return result


_BOOL = "tag:yaml.org,2002:bool"
LineLoader.yaml_implicit_resolvers = {
    first: [(tag, regexp) for tag, regexp in resolvers if tag != _BOOL]
    for first, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()}
LineLoader.add_implicit_resolver(_BOOL, re.compile(r"^(?:true|True|TRUE|false|False|FALSE)$"), list("tTfF"))
LineLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, LineLoader.construct_mapping)
LineLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_SEQUENCE_TAG, LineLoader.construct_sequence)


class YamlSyntaxError(ValueError):
    """Text that is not valid YAML (or repeats a key); `line` is where the parser noticed, where it says."""

    def __init__(self, reason: str, line: int | None):
        super().__init__(reason)
        self.line = line


def load_yaml(text: str) -> Any:
    """The document in `text`, read by LineLoader; YamlSyntaxError with the line for anything it refuses."""
    try:
        return yaml.load(text, Loader=LineLoader)
    except yaml.MarkedYAMLError as error:
        mark = error.problem_mark or error.context_mark
        raise YamlSyntaxError(f"not valid YAML ({error.problem or error.context})",
                              mark.line + 1 if mark else None) from None
    except yaml.reader.ReaderError as error:  # a character YAML forbids (a control character): its line
        line = text.count("\n", 0, error.position) + 1
        code = error.character if isinstance(error.character, int) else ord(error.character)
        raise YamlSyntaxError(f"not valid YAML (character #x{code:04x} on line {line}: {error.reason})", line) from None
    except yaml.YAMLError as error:
        raise YamlSyntaxError(f"not valid YAML ({error})", None) from None
