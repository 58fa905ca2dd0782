"""A schedule's YAML tree read from libyaml's C parser (PyYAML's ``CParser``), in the shape
ruamel's round-trip loader gives: ``CommentedMap`` and ``CommentedSeq`` with the line and column
of every list, mapping, key and item (all that :func:`.parsing.line_of` reads; an empty value's own
column may differ), and scalars made by ruamel's own constructor under ruamel's YAML 1.2 rules
(``yes`` is a string, ``0o17`` an octal int). Only the comments are missing, so it serves every
reader that checks a schedule and never writes it back; the console's document keeps the full
round trip.

It exists for speed, and to bound work: ruamel's pure-Python scanner reads a schedule of 10,000
closures in tens of seconds (``benchmarks/bench_schedule_parse.py``), and it builds the whole tree
before anything can count it. Here the tree is built from libyaml's events one at a time, so a
file that passes a cap of :mod:`.limits` (more than ``MAX_VALUES`` values, an alias counting its
whole target each time it is used; more closures or vertices than a schedule may have) is refused
as soon as the count passes, with :class:`TooLarge`.

Whatever this reader does not shape exactly as ruamel would (explicit tags, merge keys, duplicate
or non-scalar keys, directives, any YAML error) it declines with :class:`Declined`, and the caller
reads the text with ruamel, whose answer (and message) then stands."""

from __future__ import annotations

from typing import Any

from ruamel.yaml import YAML
from ruamel.yaml.comments import CommentedMap, CommentedSeq
from ruamel.yaml.error import StreamMark
from ruamel.yaml.nodes import ScalarNode
from yaml import (
    AliasEvent,
    DocumentStartEvent,
    MappingEndEvent,
    MappingStartEvent,
    ScalarEvent,
    SequenceEndEvent,
    SequenceStartEvent,
    StreamEndEvent,
    YAMLError,
)
from yaml.cyaml import CBaseLoader  # libyaml's parser, with nothing resolved or constructed
from yaml.error import MarkedYAMLError

from ..errors import brief
from .limits import LIST_CAPS, MAX_DEPTH, MAX_TOTAL_VERTICES, MAX_VALUES, TOO_DEEP, TOTAL_VALUES, TOTAL_VERTICES

_SCALAR_TAGS = frozenset(f"tag:yaml.org,2002:{name}" for name in ("str", "int", "float", "bool", "null", "timestamp"))
_STR = "tag:yaml.org,2002:str"


class Declined(Exception):
    """The text holds something only ruamel shapes exactly; read it with ruamel. ``reason`` and
    ``line`` say what, for a file too large for ruamel to read in good time."""

    def __init__(self, reason: str, line: int | None = None) -> None:
        super().__init__(reason)
        self.reason, self.line = reason, line


class TooLarge(Exception):
    """The text passes one of the caps in :mod:`.limits`: ``reason`` names it, ``line`` is where."""

    def __init__(self, reason: str, line: int | None) -> None:
        super().__init__(reason)
        self.reason, self.line = reason, line


class _Open:
    """A list or mapping being filled: where it began, its anchor, its line table, the key
    awaiting its value, and the number of values it holds so far."""

    __slots__ = ("anchor", "cap", "container", "is_list", "key", "key_at", "lines", "mark", "size", "under")

    def __init__(self, container: Any, anchor: str | None, mark: tuple[int, int], under: Any) -> None:
        self.container, self.anchor, self.mark, self.under = container, anchor, mark, under
        self.is_list = isinstance(container, CommentedSeq)
        self.cap = LIST_CAPS.get(under) if self.is_list and isinstance(under, str) else None
        container._yaml_set_line_col(*mark)
        self.lines: dict[Any, list[int]] = {}
        container.lc.data = self.lines
        self.key: Any = _NO_KEY
        self.key_at = mark
        self.size = 1


_NO_KEY = object()


class _Scalars:
    """Scalars made by ruamel's round-trip constructor under its resolver, each distinct one once."""

    def __init__(self, name: str) -> None:
        loader = YAML(typ="rt")
        loader.preserve_quotes = True
        self._resolver, self._constructor, self._name = loader.resolver, loader.constructor, name
        self._made: dict[tuple[str, str, bool], Any] = {}

    def make(self, event: Any) -> Any:
        plain = event.tag is None and event.implicit[0]
        if event.tag is not None and event.tag != "!":
            raise Declined(f"an explicit tag ({event.tag})", event.start_mark.line + 1)
        key = (event.value, event.style or "", plain)
        if event.anchor is None:  # an anchored scalar is made apart: ruamel keeps the anchor on it
            try:
                return self._made[key]
            except KeyError:
                pass
        tag = str(self._resolver.resolve(ScalarNode, event.value, (True, False))) if plain else _STR
        if tag not in _SCALAR_TAGS:
            raise Declined("a merge key (<<)", event.start_mark.line + 1)
        mark = StreamMark(self._name, event.start_mark.index, event.start_mark.line, event.start_mark.column)
        node = ScalarNode(tag, event.value, mark, mark, style=event.style or None, anchor=event.anchor)
        try:
            value = self._constructor.construct_object(node)
        except Exception:  # noqa: BLE001 - a value ruamel refuses (a bad timestamp): ruamel says how
            raise Declined(f"a value that does not read as a {tag.rsplit(':', 1)[-1]}", mark.line + 1) from None
        if event.anchor is None:
            self._made[key] = value
        return value


def quick_load(name: str, text: str) -> Any:
    """The tree of ``text`` (a schedule file's, named ``name`` in messages); :class:`Declined`
    where ruamel must read it, :class:`TooLarge` past a cap."""
    if text.startswith("%") or "\n%" in text:
        raise Declined("a directive (%YAML 1.1 would change the rules)")
    try:
        return _build(CBaseLoader(text), _Scalars(name))
    except MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        if "nesting depth" in str(exc.problem):  # libyaml's own cap, far past MAX_DEPTH
            raise TooLarge(TOO_DEEP, mark.line + 1 if mark else None) from None
        raise Declined(f"YAML does not parse: {exc.problem or exc.context}", mark.line + 1 if mark else None) from None
    except YAMLError as exc:
        raise Declined(f"YAML does not parse: {exc}") from None


def _build(parser: Any, scalars: _Scalars) -> Any:
    anchors: dict[str, tuple[Any, int, tuple[int, int]]] = {}  # value, size, where it began
    stack: list[_Open] = []
    total = documents = vertices = 0
    root: Any = None
    get_event, make = parser.get_event, scalars.make
    while True:
        event = get_event()
        kind = type(event)
        if kind is ScalarEvent:
            start = event.start_mark
            value, size, mark = make(event), 1, (start.line, start.column)
            grow = 1
            if event.anchor is not None:
                anchors[event.anchor] = (value, size, mark)
        elif kind is AliasEvent:
            if event.anchor not in anchors:
                raise Declined(f"an alias to no anchor (*{event.anchor})", event.start_mark.line + 1)
            value, size, mark = anchors[event.anchor]  # ruamel, too, gives an alias its target's line
            grow = size
        elif kind is SequenceStartEvent or kind is MappingStartEvent:
            if event.tag is not None and event.tag != "!":
                raise Declined(f"an explicit tag ({event.tag})", event.start_mark.line + 1)
            if stack and not stack[-1].is_list and stack[-1].key is _NO_KEY:
                raise Declined("a list or mapping as a key", event.start_mark.line + 1)
            container = CommentedSeq() if kind is SequenceStartEvent else CommentedMap()
            under = stack[-1].key if stack and not stack[-1].is_list else None
            stack.append(_Open(container, event.anchor, (event.start_mark.line, event.start_mark.column), under))
            if len(stack) > MAX_DEPTH:
                raise TooLarge(TOO_DEEP, event.start_mark.line + 1)
            total += 1
            if total > MAX_VALUES:
                raise TooLarge(TOTAL_VALUES, event.start_mark.line + 1)
            continue
        elif kind is SequenceEndEvent or kind is MappingEndEvent:
            done = stack.pop()
            value, size, mark = done.container, done.size, done.mark
            if done.anchor is not None:
                anchors[done.anchor] = (value, size, mark)
            grow = 0  # counted as it was filled
        elif kind is DocumentStartEvent:
            documents += 1
            if documents > 1:
                raise Declined("a second document (a schedule is one)", event.start_mark.line + 1)
            continue
        elif kind is StreamEndEvent:
            return root
        else:  # the stream's start, a document's end
            continue
        total += grow
        if total > MAX_VALUES:
            raise TooLarge(TOTAL_VALUES, event.start_mark.line + 1)
        if not stack:
            root = value
            continue
        # Put the finished value into the list or mapping it belongs to: an item, a key or a value.
        top = stack[-1]
        top.size += size
        if top.is_list:
            index = list.__len__(top.container)
            if top.cap is not None:
                vertices += top.under == "polygon"
                if index >= top.cap[0]:
                    raise TooLarge(top.cap[1].format(n=index + 1), mark[0] + 1)
                if vertices > MAX_TOTAL_VERTICES:
                    raise TooLarge(f"{TOTAL_VERTICES}: this is vertex {vertices:,}", mark[0] + 1)
            top.lines[index] = [mark[0], mark[1]]
            list.append(top.container, value)
        elif top.key is _NO_KEY:
            if isinstance(value, (CommentedSeq, CommentedMap)):
                raise Declined("a list or mapping as a key", mark[0] + 1)
            if value in top.container:
                raise Declined(f"a duplicate key ({brief(value)})", mark[0] + 1)
            top.key, top.key_at = value, mark
        else:
            top.container[top.key] = value
            top.lines[top.key] = [top.key_at[0], top.key_at[1], mark[0], mark[1]]
            top.key = _NO_KEY
