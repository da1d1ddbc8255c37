"""``l1arm dashboard``: serve the interactive viser dashboard until interrupted (a thin call into
``app.dashboard.server.serve``, imported only by this command: viser is not loaded otherwise)."""

from __future__ import annotations

NAME = "dashboard"


def register(sub) -> None:
    dash = sub.add_parser(NAME, help="serve the interactive viser dashboard")
    dash.add_argument("--robot", default=None)
    dash.add_argument("--scenario", default="drag")
    dash.add_argument("--host", default="127.0.0.1")
    dash.add_argument("--port", type=int, default=8080)
    dash.add_argument("--test-mode", action="store_true", help="light rendering (no environment map, no shadows)")
    dash.add_argument("--allow-origin", action="append", default=[], metavar="ORIGIN",
                      help="also accept browsers from this origin (a proxy in front of the dashboard); repeatable")
    dash.add_argument("--allow-host", action="append", default=[], metavar="NAME",
                      help="also accept this Host name (with --host 0.0.0.0 or ::, only this machine's addresses and "
                           "localhost are accepted otherwise: DNS rebinding); repeatable")
    dash.add_argument("--margin-map", metavar="DIR",
                      help="show the critical delay over (Γ, ωc) from this `l1arm sweep margin-map --out DIR` folder")
    dash.set_defaults(handler=main)


def main(args) -> int:
    from app.dashboard.server import serve

    return serve(robot=args.robot, scenario=args.scenario, host=args.host, port=args.port, test_mode=args.test_mode,
                 allowed_origins=tuple(args.allow_origin), margin_map=args.margin_map,
                 allowed_hosts=tuple(args.allow_host))
