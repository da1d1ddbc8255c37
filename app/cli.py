"""l1arm command line: builds the parser from the commands wing and dispatches; nothing else.

    l1arm run SCENARIO [--set KEY=VALUE ...] [--json] [--out DIR]
    l1arm compare SCENARIO [--controllers l1,l1-pc,mrac,pd,reference-system] [--set KEY=VALUE ...] [--json]
                  [--out DIR]
    l1arm critical-delay SCENARIO [--set ...] [--horizon S] [--resolution S] [--max S] [--floquet] [--json]
    l1arm margin SCENARIO [--set ...] [--method auto|linear|floquet] [--rho R | --rho-range A B N] [--json]
                 [--out DIR]
    l1arm sweep SPEC [--set KEY=VALUE ...] [--workers N | --scheduler tcp://HOST:PORT [--wait-for-workers S]]
                [--out DIR] [--json] [--plan] [--resume]
    l1arm reproduce [--out DIR]
    l1arm bench [--json] [--quick]
    l1arm dashboard [--robot NAME] [--scenario NAME] [--host HOST] [--port PORT] [--allow-origin ORIGIN ...]
                    [--allow-host NAME ...] [--margin-map DIR]

Each subcommand is one module of ``app/commands/`` (``register(sub)`` adds its parser and sets
its handler); adding one is a module there and a line in ``COMMANDS``. Bad input (unknown
scenario, robot or key, a value that is not a number or out of range, a damaged file, a full
disk) is a one-line error on stderr and exit status 2; Ctrl-C is one line and 130, SIGTERM one
line and 143, at any moment, start-up included (the commands are imported inside ``main``).
"""

from __future__ import annotations

import argparse
import importlib
import os
import signal
import sys
import threading

from .errors import AppError, UsageError

#: the commands wing's modules (``app.commands.NAME``, imported by ``build_parser``), in ``l1arm --help``'s order
COMMANDS = ("run", "compare", "critical_delay", "margin", "sweep", "reproduce", "bench", "dashboard")
EXIT_USAGE = 2
EXIT_INTERRUPTED = 130  # 128 + SIGINT, as a shell reports it
EXIT_TERMINATED = 128 + signal.SIGTERM
EXIT_BROKEN_PIPE = 128 + signal.SIGPIPE  # the reader of stdout went away (l1arm ... | head)


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised where the program is, so that what stops on Ctrl-C (pool workers, the
    dashboard's margin worker) stops alike; a ``KeyboardInterrupt`` for every cleanup path."""


def _on_sigterm(signum, frame):
    raise Terminated()


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit 2 (argparse's own prints the usage too)
        prog = self.prog.removeprefix("l1arm").strip()
        raise UsageError(f"{prog}: {message}" if prog else message)


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="l1arm", description="Robust adaptive (L1) control of manipulators (Nguyen & Dankowicz 2014)")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for name in COMMANDS:
        importlib.import_module(f"app.commands.{name}").register(sub)
    return p


def main(argv: list[str] | None = None) -> int:
    in_main_thread = threading.current_thread() is threading.main_thread()  # signal handlers live there only
    previous = signal.signal(signal.SIGTERM, _on_sigterm) if in_main_thread else None
    try:
        args = build_parser().parse_args(argv)
        return args.handler(args)
    except AppError as exc:
        print(f"l1arm: error: {exc}".splitlines()[0], file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt as exc:
        what = "terminated (SIGTERM)" if isinstance(exc, Terminated) else "interrupted"
        print(f"l1arm: {what}; every file written so far is whole (each is written to a temporary name "
              "and renamed), the one being written was not", file=sys.stderr)
        return EXIT_TERMINATED if isinstance(exc, Terminated) else EXIT_INTERRUPTED
    except BrokenPipeError:
        # nobody reads stdout any more: say nothing more there (Python would complain again at exit)
        try:
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        except (OSError, ValueError):  # stdout is not a file descriptor (captured): nothing will flush to it
            sys.stdout = open(os.devnull, "w")  # noqa: SIM115 - lives until exit
        return EXIT_BROKEN_PIPE
    finally:
        if in_main_thread:
            signal.signal(signal.SIGTERM, previous)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
