"""YAML read as data and nothing more: ``yaml.safe_load`` semantics, plus limits.

A scenario is a few hundred bytes of mappings, so the loader refuses what no scenario needs and
what an attacker or an accident could use: files over ``MAX_BYTES`` (refused before parsing),
text that is not UTF-8, aliases (``*ref``: an alias bomb of a few hundred bytes expands to
gigabytes), nesting deeper than ``MAX_DEPTH`` and duplicate keys (YAML says last wins; here it
is an error naming the key). Error messages never quote the file's content beyond ~80 characters.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path

import yaml

from app.errors import ScenarioError, quoted

MAX_BYTES = 1 << 20  # 1 MiB: a scenario is a few hundred bytes
MAX_DEPTH = 32


class _Refused(yaml.YAMLError):
    def __init__(self, key: str, message: str):
        super().__init__(message)
        self.key, self.message = key, message


class _StrictLoader(yaml.SafeLoader):
    """SafeLoader without aliases, deep nesting or duplicate keys."""

    def __init__(self, stream):
        super().__init__(stream)
        self._depth = 0

    def compose_node(self, parent, index):
        if self.check_event(yaml.AliasEvent):
            event = self.peek_event()
            raise _Refused("<file>", f"line {event.start_mark.line + 1}: YAML aliases (*name) are not accepted")
        self._depth += 1
        try:
            if self._depth > MAX_DEPTH:
                mark = self.peek_event().start_mark
                raise _Refused("<file>", f"line {mark.line + 1}: nested deeper than {MAX_DEPTH} levels")
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1

    def construct_mapping(self, node, deep=False):
        seen = set()
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=True)
            try:
                duplicate = key in seen
            except TypeError:  # an unhashable key: SafeLoader reports it below
                continue
            if duplicate:
                raise _Refused(str(key), f"line {key_node.start_mark.line + 1}: duplicate key")
            seen.add(key)
        return super().construct_mapping(node, deep=deep)


def parse_yaml(text: str, source: str):
    """The data of a YAML text; ``ScenarioError`` naming ``source`` for anything refused."""
    try:
        return yaml.load(text, Loader=_StrictLoader)  # noqa: S506 - _StrictLoader is a SafeLoader
    except _Refused as exc:
        raise ScenarioError(source, exc.key, exc.message) from None
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark
        where = f"line {mark.line + 1}, column {mark.column + 1}: " if mark is not None else ""
        raise ScenarioError(source, "<file>", f"not valid YAML: {where}{quoted(exc.problem or '', 80)}") from None
    except yaml.YAMLError as exc:
        raise ScenarioError(source, "<file>", f"not valid YAML: {quoted(str(exc).splitlines()[0], 80)}") from None
    except RecursionError:  # pragma: no cover - MAX_DEPTH stops nesting first
        raise ScenarioError(source, "<file>", f"nested deeper than {MAX_DEPTH} levels") from None


def read_yaml_file(path: Path):
    """Read and parse a scenario file: size checked first, UTF-8 strictly (a BOM is allowed)."""
    source = str(path)
    try:
        # opened without blocking (a FIFO would wait for a writer), then checked on the open file itself
        with open(os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0)), "rb") as fh:
            info = os.fstat(fh.fileno())
            if not stat.S_ISREG(info.st_mode):  # /dev/zero would never end the read
                raise ScenarioError(source, "<file>", "expected a regular file, got a device, FIFO or socket")
            if info.st_size > MAX_BYTES:
                raise ScenarioError(source, "<file>", f"{info.st_size} bytes: expected a scenario file of at most "
                                                      f"{MAX_BYTES // 1024} KiB")
            data = fh.read(MAX_BYTES + 1)  # bounded: a file that grew since fstat is cut, then refused
    except OSError as exc:
        raise ScenarioError(source, "<file>", f"cannot read it ({exc.strerror or exc})") from None
    if len(data) > MAX_BYTES:
        raise ScenarioError(source, "<file>", f"expected a scenario file of at most {MAX_BYTES // 1024} KiB")
    if b"\x00" in data:
        raise ScenarioError(source, "<file>", "expected UTF-8 text, got binary data (a NUL byte)")
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise ScenarioError(source, "<file>", f"expected UTF-8 text, got a byte that is not UTF-8 at offset "
                                              f"{exc.start}") from None
    return parse_yaml(text, source)
