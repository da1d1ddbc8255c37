"""Every error the CLI can print is an ``AppError``: each exception the app raises is one, and bad
input of every kind ends as one line on stderr with exit status 2 (never a traceback)."""

from __future__ import annotations

import argparse
import ast
import typing
import builtins
import importlib
from pathlib import Path

import pytest

from app import cli
from app.cli import main
from app.config import safe_yaml
from app.errors import AppError

ROOT = Path(__file__).resolve().parents[1]
#: raised and converted inside the app: argparse turns ArgumentTypeError into ``_Parser.error`` →
#: UsageError; ``parse_yaml`` turns its loader's refusals into ScenarioError; SIGTERM is raised as
#: ``cli.Terminated`` (an interrupt, so every cleanup path runs) and ``cli.main`` returns 143
# converted where they are caught; AttributeError is __getattr__'s protocol (app/dashboard/push.py)
CONVERTED = {argparse.ArgumentTypeError, safe_yaml._Refused, cli.Terminated, AttributeError}


def _raised_classes():
    for path in sorted((ROOT / "app").rglob("*.py")):
        parts = path.relative_to(ROOT).with_suffix("").parts
        module = importlib.import_module(".".join(parts[:-1] if parts[-1] == "__init__" else parts))
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Raise) and isinstance(node.exc, ast.Call):
                func = node.exc.func
                if isinstance(func, ast.Name):
                    cls = getattr(module, func.id, None) or getattr(builtins, func.id)
                elif isinstance(func, ast.Attribute) and isinstance(func.value, ast.Name):
                    cls = getattr(getattr(module, func.value.id), func.attr)
                else:
                    continue
                if not isinstance(cls, type):  # a factory of the exception: its annotated return type
                    cls = typing.get_type_hints(cls).get("return")
                yield f"{module.__name__}:{node.lineno}", cls


def test_every_exception_the_app_raises_is_an_app_error():
    """Each ``raise SomeError(...)`` under app/ raises a subclass of AppError."""
    found = list(_raised_classes())
    assert len(found) > 20  # the scan sees the raises
    wrong = [(where, getattr(cls, "__name__", cls)) for where, cls in found
             if cls not in CONVERTED and not (isinstance(cls, type) and issubclass(cls, AppError))]
    assert wrong == []


BAD_INPUTS = [
    ["run", "no-such-scenario"],
    ["run", "sinusoid", "--set", "controller.gama=1"],
    ["run", "sinusoid", "--set", "controller.gamma=-1"],
    ["run", "sinusoid", "--set", "controller.a_m=3"],
    ["run", "sinusoid", "--set", "robot=nope"],
    ["run", "sinusoid", "--set", "initial.q=[1, 2]"],
    ["run", "sinusoid", "--set", "duration=1e-9"],
    ["run", "sinusoid", "--set", "duration=1e9"],
    ["run", "sinusoid", "--set", "delay.seconds=1e6"],
    ["run", "sinusoid", "--set", "seed=-1"],
    ["run", "sinusoid", "--set", f"seed={2**64}"],
    ["run", "sinusoid", "--set", "nokeyvalue"],
    ["critical-delay", "sinusoid", "--horizon", "1e-9"],
    ["critical-delay", "sinusoid", "--resolution", "1", "--max", "0.5"],
    ["critical-delay", "sinusoid", "--max", "-1"],
    ["dashboard", "--robot", "nope"],
    ["dashboard", "--scenario", "nope"],
    ["dashboard", "--port", "0"],
    ["frobnicate"],
]


@pytest.mark.parametrize("argv", BAD_INPUTS, ids=[" ".join(a) for a in BAD_INPUTS])
def test_bad_input_is_one_line_and_exit_2(argv, capsys):
    """Exit status 2 and exactly one line on stderr that starts with ``l1arm: error:``."""
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("l1arm: error: ") and err.count("\n") == 1, err
    assert len(err) < 400
