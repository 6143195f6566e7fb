"""Safe YAML loading for task files: plain data only, with line numbers and limits.

A task file is one YAML document of mappings, sequences, text, numbers, booleans and
nulls. :func:`load_yaml` parses it with PyYAML's pure-Python scanner, parser and
composer, then builds the Python values itself, so no YAML tag can create an object:
``!!python/...`` tags, other language-specific tags, ``!!binary``, ``!!timestamp``,
``!!set`` and merge keys (``<<``) are rejected with the line they are on.

Scalars resolve by the YAML 1.2 core schema: ``true``/``false`` (three spellings
each) are booleans, ``null``/``~``/empty is null, ``12``, ``0x1f``, ``0o17`` are
integers, ``1.5``, ``1e-3``, ``.inf``, ``.nan`` are floats, everything else is text
(so ``yes``, ``no``, ``on`` and ``off`` stay text, unlike YAML 1.1). Quoted scalars
are always text.

Limits guard against hostile or broken files: at most
:data:`~pipeline.tasks.files.MAX_BYTES` bytes (files are read by :mod:`pipeline.tasks.files`), at
most :data:`MAX_NODES` values after expanding aliases (a "billion laughs" document
hits this), nesting at most :data:`MAX_DEPTH` deep, no recursive aliases, no
duplicate keys, valid UTF-8 only. Every problem raises
:class:`~pipeline.exceptions.InputError` naming the file and the 1-based line.

The returned :class:`YamlDocument` keeps, for every value, the line of its node
and, for every mapping entry, the line of its key, addressed by the path of keys
and list indices from the root, e.g. ``("poses", 2, "position_m", 0)``.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass

import yaml
from yaml.composer import Composer
from yaml.events import AliasEvent, Event
from yaml.nodes import MappingNode, Node, ScalarNode, SequenceNode
from yaml.parser import Parser
from yaml.reader import Reader
from yaml.resolver import BaseResolver
from yaml.scanner import Scanner

from pipeline.exceptions import InputError
from pipeline.tasks.files import MAX_BYTES

MAX_NODES = 200_000  # values after alias expansion
MAX_DEPTH = 32  # nesting of mappings and sequences

YamlPath = tuple[str | int, ...]
YamlValue = None | bool | int | float | str | list["YamlValue"] | dict[str, "YamlValue"]

_CORE = "tag:yaml.org,2002:"
_STR, _INT, _FLOAT, _BOOL, _NULL = (_CORE + t for t in ("str", "int", "float", "bool", "null"))
_SEQ, _MAP = _CORE + "seq", _CORE + "map"

_NULL_RE = re.compile(r"(?:~|null|Null|NULL|)\Z")
_BOOL_RE = re.compile(r"(?:true|True|TRUE|false|False|FALSE)\Z")
_INT_RE = re.compile(r"(?:[-+]?[0-9]+|0o[0-7]+|0x[0-9a-fA-F]+)\Z")
_FLOAT_RE = re.compile(
    r"(?:[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?"
    r"|[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN))\Z"
)


class _CoreResolver(BaseResolver):
    """Implicit tags of the YAML 1.2 core schema, nothing else."""


_CoreResolver.add_implicit_resolver(_BOOL, _BOOL_RE, list("tTfF"))
_CoreResolver.add_implicit_resolver(_NULL, _NULL_RE, ["~", "n", "N", ""])
_CoreResolver.add_implicit_resolver(_INT, _INT_RE, list("-+0123456789"))
_CoreResolver.add_implicit_resolver(_FLOAT, _FLOAT_RE, list("-+.0123456789"))


class _LimitExceeded(Exception):
    """Raised inside the composer; carries the 0-based line of the offending node."""

    def __init__(self, message: str, line0: int) -> None:
        super().__init__(message)
        self.message = message
        self.line0 = line0


class _AliasUse(Node):
    """Where an alias (``*name``) is used: the anchored node and the alias's own mark."""

    def __init__(self, target: Node, start_mark: yaml.Mark | None) -> None:
        super().__init__(target.tag, target.value, start_mark, start_mark)
        self.target = target


class _DepthLimitedComposer(Composer):
    """PyYAML's composer with a bound on nesting depth (it recurses per level) that
    also remembers where each alias is used."""

    # PyYAML's Parser provides it; _Loader lists Parser before this class.
    peek_event: Callable[[], Event]

    def __init__(self) -> None:
        super().__init__()
        self._depth = 0

    def compose_node(self, parent: Node | None, index: int) -> Node | None:
        event = self.peek_event()
        # The pure-Python parser marks every event with a yaml.error.Mark.
        mark = event.start_mark if isinstance(event.start_mark, yaml.error.Mark) else None
        if isinstance(event, AliasEvent):
            target = super().compose_node(parent, index)
            assert target is not None, "PyYAML resolves an alias to its anchored node or raises"
            return _AliasUse(target, mark)
        self._depth += 1
        try:
            if self._depth > MAX_DEPTH:
                raise _LimitExceeded(f"nested more than {MAX_DEPTH} levels deep", mark.line if mark else 0)
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1


class _Loader(Reader, Scanner, Parser, _DepthLimitedComposer, _CoreResolver):
    """Scanner, parser, depth-limited composer and core-schema resolver; no constructor."""

    def __init__(self, text: str) -> None:
        Reader.__init__(self, text)
        Scanner.__init__(self)
        Parser.__init__(self)
        _DepthLimitedComposer.__init__(self)
        _CoreResolver.__init__(self)


@dataclass(frozen=True)
class YamlDocument:
    """Plain data of a YAML document with the line of every node.

    ``value_lines[path]`` is the 1-based line where the value at ``path`` starts;
    ``key_lines[path]`` the line of the mapping key that leads to it (absent for list
    items and the root).
    """

    data: YamlValue
    source: str
    value_lines: Mapping[YamlPath, int]
    key_lines: Mapping[YamlPath, int]

    def line_of(self, path: YamlPath, *, key: bool = False) -> int | None:
        """Line of ``path``'s key (``key=True``, when it has one) or value, else of its
        nearest recorded ancestor."""
        if key and path in self.key_lines:
            return self.key_lines[path]
        for end in range(len(path), -1, -1):
            if path[:end] in self.value_lines:
                return self.value_lines[path[:end]]
        return None

    def value_at(self, path: YamlPath) -> YamlValue:
        """The value at ``path``, or ``None`` when the path does not exist."""
        value: YamlValue = self.data
        for part in path:
            if isinstance(value, dict) and isinstance(part, str):
                value = value.get(part)  # None when absent, which ends the walk
            elif isinstance(value, list) and isinstance(part, int) and 0 <= part < len(value):
                value = value[part]
            else:
                return None
        return value


def load_yaml(content: str | bytes, source: str = "<memory>") -> YamlDocument:
    """Parse one YAML document into plain data, keeping node lines (see the module doc)."""
    text = _decode(content, source)
    try:
        loader = _Loader(text)  # the reader rejects control characters here, before parsing
    except yaml.reader.ReaderError as error:
        raise InputError(
            f"the file holds the control character #x{error.character:04x}, which YAML does not allow",
            file=source,
            line=text[: error.position].count("\n") + 1,
        ) from None
    try:
        root = loader.get_single_node()
    except yaml.MarkedYAMLError as error:
        mark = error.problem_mark or error.context_mark
        problem = " ".join(str(p) for p in (error.context, error.problem) if p)
        hint = next((h for key, h in _HINTS.items() if key in problem), "")
        shown = _caret(text, mark.line, mark.column) if mark else ""
        raise InputError(
            f"malformed YAML: {problem}{hint}{shown}", file=source, line=mark.line + 1 if mark else None
        ) from None
    except yaml.YAMLError as error:
        raise InputError(f"malformed YAML: {error}", file=source) from None
    except _LimitExceeded as error:
        raise InputError(error.message, file=source, line=error.line0 + 1) from None
    finally:
        loader.dispose()
    if root is None:
        raise InputError("the file holds no YAML document", file=source, line=1)
    builder = _Builder(source)
    data = builder.build(root, ())
    return YamlDocument(data=data, source=source, value_lines=builder.value_lines, key_lines=builder.key_lines)


# Plain-language hints for PyYAML's scanner and parser messages.
_HINTS = {
    "mapping values are not allowed here": (
        " (a ':' where no new key can start: check that this line is indented like its siblings, that the "
        "line above is complete, and that every key has a space after its colon; quote text holding ': ')"
    ),
    "could not find expected ':'": " (a line that is neither 'key: value' nor a list item: a missing colon, or "
    "an unclosed quote or bracket above)",
    "expected <block end>, but found": " (this line is indented differently from the lines before it)",
}


def _caret(text: str, line0: int, column: int) -> str:
    """The offending line (0-based ``line0``) and a caret under ``column``, for an error message."""
    lines = text.splitlines()
    if not 0 <= line0 < len(lines):
        return ""
    return f"\n    {lines[line0]}\n    {' ' * column}^"


def document_from_data(data: object, source: str = "<dict>") -> YamlDocument:
    """A :class:`YamlDocument` (no lines) of Python data shaped like a task file.

    Mappings with text keys, lists or tuples, text, booleans, finite or non-finite
    numbers (NumPy scalars and arrays included) and ``None`` are accepted and copied
    into plain values; anything else raises :class:`InputError` naming its path.
    """
    return YamlDocument(data=_plain(data, (), source), source=source, value_lines={}, key_lines={})


def _plain(value: object, path: YamlPath, source: str) -> YamlValue:
    if value is None or isinstance(value, bool | int | float | str):
        return value
    if hasattr(value, "tolist") and callable(value.tolist):  # NumPy scalars and arrays
        return _plain(value.tolist(), path, source)
    if isinstance(value, Mapping):
        out: dict[str, YamlValue] = {}
        for key, item in value.items():
            if not isinstance(key, str):
                raise InputError(f"keys must be text (got {key!r})", file=source, field=_dotted(path) or None)
            out[key] = _plain(item, (*path, key), source)
        return out
    if isinstance(value, list | tuple):
        return [_plain(item, (*path, index), source) for index, item in enumerate(value)]
    raise InputError(f"must be plain data (got a {type(value).__name__})", file=source, field=_dotted(path) or None)


def _dotted(path: YamlPath) -> str:
    out = ""
    for part in path:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else part)
    return out


def _decode(content: str | bytes, source: str) -> str:
    size = len(content.encode("utf-8", "surrogatepass")) if isinstance(content, str) else len(content)
    if size > MAX_BYTES:
        raise InputError(f"the document is larger than the limit of {MAX_BYTES} bytes", file=source)
    if isinstance(content, str):
        return content
    try:
        return content.decode("utf-8-sig")
    except UnicodeDecodeError as error:
        line = content[: error.start].count(b"\n") + 1
        raise InputError(
            f"the file is not valid UTF-8 (byte 0x{content[error.start]:02x} at offset {error.start})",
            file=source,
            line=line,
        ) from None


def _short_tag(tag: str) -> str:
    return "!!" + tag[len(_CORE) :] if tag.startswith(_CORE) else tag


class _Builder:
    """Turns composed nodes into plain values, recording lines and enforcing limits."""

    def __init__(self, source: str) -> None:
        self.source = source
        self.value_lines: dict[YamlPath, int] = {}
        self.key_lines: dict[YamlPath, int] = {}
        self._count = 0
        self._stack: set[int] = set()
        self._alias_uses: list[Node] = []

    def _error(self, message: str, node: Node) -> InputError:
        return InputError(message, file=self.source, line=node.start_mark.line + 1)

    def build(self, node: Node, path: YamlPath) -> YamlValue:
        if isinstance(node, _AliasUse):
            self._alias_uses.append(node)
            try:
                value = self.build(node.target, path)
            finally:
                self._alias_uses.pop()
            self.value_lines[path] = node.start_mark.line + 1
            return value
        self._count += 1
        if self._count > MAX_NODES:
            outermost = self._alias_uses[0] if self._alias_uses else node
            raise self._error(f"the document expands to more than {MAX_NODES} values through aliases", outermost)
        if len(path) > MAX_DEPTH:
            raise self._error(f"nested more than {MAX_DEPTH} levels deep (through aliases)", node)
        self.value_lines[path] = node.start_mark.line + 1
        self._check_tag(node)
        if isinstance(node, ScalarNode):
            return self._scalar(node)
        if id(node) in self._stack:
            raise self._error("recursive alias: a node contains itself", node)
        self._stack.add(id(node))
        try:
            if isinstance(node, SequenceNode):
                return [self.build(item, path + (i,)) for i, item in enumerate(node.value)]
            if isinstance(node, MappingNode):
                return self._mapping(node, path)
            raise self._error(f"unexpected YAML node {type(node).__name__}", node)  # _check_tag lets none through
        finally:
            self._stack.discard(id(node))

    def _check_tag(self, node: Node) -> None:
        tag = node.tag
        expected = {ScalarNode: (_STR, _INT, _FLOAT, _BOOL, _NULL), SequenceNode: (_SEQ,), MappingNode: (_MAP,)}
        if tag in expected[type(node)]:
            return
        if tag.startswith(_CORE + "python/"):
            raise self._error(
                f"Python object tags ({_short_tag(tag)}) are not allowed: a task file holds plain data", node
            )
        if tag == _CORE + "merge":
            raise self._error("merge keys (<<) are not supported: write the keys out", node)
        raise self._error(
            f"the tag {_short_tag(tag)} is not supported here: use plain text, numbers, booleans, lists and mappings",
            node,
        )

    def _scalar(self, node: ScalarNode) -> YamlValue:
        value, tag = str(node.value), node.tag
        if tag == _STR:
            return value
        if tag == _NULL and _NULL_RE.match(value):
            return None
        if tag == _BOOL and _BOOL_RE.match(value):
            return value.lower() == "true"
        if tag == _INT and _INT_RE.match(value):
            try:
                if value.startswith(("0x", "0o")):
                    return int(value[2:], 16 if value[1] == "x" else 8)
                return int(value, 10)
            except ValueError:
                raise self._error(f"the integer {value[:20]}... has too many digits", node) from None
        if tag == _FLOAT and _FLOAT_RE.match(value):
            lowered = value.lower()
            if lowered.endswith(".nan"):
                return float("nan")
            if lowered.endswith(".inf"):
                return float("-inf") if lowered.startswith("-") else float("inf")
            return float(value)
        raise self._error(f"{value!r} is not a valid {_short_tag(tag)} value", node)

    def _mapping(self, node: MappingNode, path: YamlPath) -> dict[str, YamlValue]:
        out: dict[str, YamlValue] = {}
        for key_node, value_node in node.value:
            self._check_tag(key_node)
            if not isinstance(key_node, ScalarNode) or key_node.tag != _STR:
                raise self._error("mapping keys must be plain text", key_node)
            key = str(key_node.value)
            if key == "<<" and key_node.style is None:
                raise self._error("merge keys (<<) are not supported: write the keys out", key_node)
            if key in out:
                first = self.key_lines[path + (key,)]
                raise self._error(f"duplicate key {key!r} (first given on line {first})", key_node)
            self.key_lines[path + (key,)] = key_node.start_mark.line + 1
            out[key] = self.build(value_node, path + (key,))
        return out
