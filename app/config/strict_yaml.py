"""Strict loading of frozen dataclasses from YAML mappings.

Unknown keys, missing required keys and values of the wrong kind raise ``Invalid`` naming the
dotted key; the caller adds the source (a file or ``--set``). Dataclass ``__post_init__`` checks
raise ``Invalid`` too (or a ``ValueError`` carrying ``name`` and ``expected``).
"""

import dataclasses
import functools
import math
import types
import typing

from app.errors import AppError, ScenarioError, quoted

from .safe_yaml import parse_yaml

JointSpec = typing.Union[str, list]  # a keyword ("zero", "home", ...) or a list of numbers


class Invalid(AppError):
    """A value at ``key`` that the strict loader refuses (the loader adds the source)."""

    def __init__(self, key: str, message: str):
        self.key, self.message = key, message
        super().__init__(f"key {quoted(key)}: {message}")


# -- validation helpers (raise Invalid; the loader adds the source) -----------------------------
def finite(key, value, minimum=None, strict=False):
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise Invalid(key, f"expected a finite number, got {quoted(value)}")
    if minimum is not None and (value <= minimum if strict else value < minimum):
        raise Invalid(key, f"expected a number {'>' if strict else '>='} {minimum:g}, got {quoted(value)}")


def choice(key, value, allowed):
    if value not in allowed:
        raise Invalid(key, f"expected one of {' | '.join(allowed)}, got {quoted(value)}")


def joint_spec(key, value, words):
    if isinstance(value, str):
        if value not in words:
            raise Invalid(key, f"expected {' | '.join(words)} or a list of numbers, got {quoted(value)}")
        return
    if not isinstance(value, list) or not value:
        raise Invalid(key, f"expected {' | '.join(words)} or a list of numbers, got {quoted(value)}")
    for x in value:
        finite(key, x)


# -- the strict loader -------------------------------------------------------------------------
def _coerce(key: str, tp, value):
    origin = typing.get_origin(tp)
    if tp is float:
        if isinstance(value, str):  # YAML 1.1 reads 1e5 (no dot) as a string
            try:
                return float(value.strip())
            except ValueError:
                pass
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise Invalid(key, f"expected a number, got {quoted(value)}")
        return float(value)
    if tp is int:
        if isinstance(value, bool) or not (isinstance(value, int) or (isinstance(value, float) and value.is_integer())):
            raise Invalid(key, f"expected an integer, got {quoted(value)}")
        return int(value)
    if tp is bool:
        if not isinstance(value, bool):
            raise Invalid(key, f"expected true or false, got {quoted(value)}")
        return value
    if tp is str:
        if not isinstance(value, str):
            raise Invalid(key, f"expected a string, got {quoted(value)}")
        return value
    if tp is JointSpec:
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            return [float(value)]
        if isinstance(value, str):
            try:
                return [float(value.strip())]
            except ValueError:
                pass
        if isinstance(value, list):
            return [_coerce(key, float, x) for x in value]
        return value
    if origin is typing.Union or origin is types.UnionType:  # Optional[float], float | None
        args = [a for a in typing.get_args(tp) if a is not type(None)]
        return None if value is None else _coerce(key, args[0], value)
    if dataclasses.is_dataclass(tp):
        return value if isinstance(value, tp) else build(tp, value, key)  # built already: a robot variant
    raise Invalid(key, f"unsupported type {tp!r}")  # pragma: no cover


@functools.cache
def schema(cls) -> tuple[dict, dict]:
    """(type hints, fields by name) of a dataclass: resolved once per class (a sweep builds 1e5 scenarios)."""
    return typing.get_type_hints(cls), {f.name: f for f in dataclasses.fields(cls)}


def build(cls, data, prefix: str = ""):
    if not isinstance(data, dict):
        raise Invalid(prefix or "<top>", f"expected a mapping, got {quoted(data)}")
    hints, names = schema(cls)
    for key in data:
        if key not in names:
            dotted = f"{prefix}.{key}" if prefix else str(key)
            raise Invalid(dotted, f"unknown key; allowed here: {', '.join(names)}")
    kwargs = {}
    for name, f in names.items():
        dotted = f"{prefix}.{name}" if prefix else name
        if name in data:
            kwargs[name] = _coerce(dotted, hints[name], data[name])
        elif f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
            raise Invalid(dotted, "missing key (required)")
    try:
        return cls(**kwargs)
    except Invalid:
        raise
    except ValueError as exc:  # InvalidParameter from the controller config names its key
        key = getattr(exc, "name", prefix or "<top>")
        expected = getattr(exc, "expected", None)
        message = f"expected {expected}, got {quoted(exc.value)}" if expected else str(exc)
        raise Invalid(key, message) from None


def parse_override(text: str) -> tuple[str, object]:
    """'a.b=value' -> ('a.b', value parsed as YAML scalar/list)."""
    if "=" not in text:
        raise ScenarioError("--set", text, "expected KEY=VALUE")
    key, raw = text.split("=", 1)
    key = key.strip()
    if not key:
        raise ScenarioError("--set", text, "expected KEY=VALUE")
    try:
        value = parse_yaml(raw, "--set") if raw.strip() else raw
    except ScenarioError:
        value = raw  # not YAML: the text itself (the key's type check says if that is wrong)
    return key, value


#: an override: 'KEY=VALUE' text as --set gives it, or (key, value) already parsed (a sweep's axis value)
Override = typing.Union[str, tuple]


def override_pair(item: Override) -> tuple[str, object]:
    """(key, value) of an override; text is parsed (``parse_override``), a pair is taken as it is."""
    return item if isinstance(item, tuple) else parse_override(item)


def apply_overrides(raw: dict, overrides: list[Override]) -> dict:
    out = _deep_copy(raw)
    for item in overrides:
        key, value = override_pair(item)
        parts = key.split(".")
        node = out
        for part in parts[:-1]:
            child = node.get(part)
            if child is None:
                child = {}
                node[part] = child
            if not isinstance(child, dict):
                raise ScenarioError("--set", key, f"{quoted(part)} is not a section")
            node = child
        node[parts[-1]] = value
    return out


def _deep_copy(d):
    return {k: _deep_copy(v) if isinstance(v, dict) else (list(v) if isinstance(v, list) else v) for k, v in d.items()}


