"""The commands wing: one module per ``l1arm`` subcommand, between the dashboard and ``app.cli``.

Each module has ``NAME``, a library call that returns a typed result (``run_command`` → ``RunReport``,
``run_sweep`` → ``SweepResult``, ...), ``register(sub)`` (its argparse parser, handler = ``main``)
and ``main(args) -> int``, the thin printer. ``app.cli`` lists the modules and dispatches.
"""
