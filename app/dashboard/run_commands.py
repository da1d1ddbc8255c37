"""The run's commands (Play / Pause, Step, Reset, the history's back / forward / scrub / branch,
Download data) and the Ctrl-drag's pull, applied by the simulation thread between periods."""

from __future__ import annotations

from .framing import reach_of
from .push import pull, push_source
from .rewind import rewind_command


def run_command(loop, cmd: str) -> None:
    """One command from the panel, the keys or the command palette, applied between periods."""
    if cmd == "reset":
        keep_paused = loop.paused and not loop.halted_reason  # paused by the user: stays paused
        loop.rebuild()
        if keep_paused:
            pause(loop)
        loop.view.notify("Reset", "The simulation restarted from its initial state"
                         + (" (paused: ▶ Play or space runs it)." if keep_paused else "."))
    elif cmd == "toggle":
        resume(loop) if loop.paused else pause(loop)
    elif cmd == "pause":
        pause(loop)
    elif cmd == "resume":
        resume(loop)
    elif cmd in ("back", "forward") or cmd.startswith("scrub:") or cmd == "branch":
        rewind(loop, cmd)
    elif cmd == "step":
        if loop.rewind.rewound:
            rewind(loop, "forward")
        elif loop.halted_reason:
            cannot_resume(loop)
        else:
            loop.paused = True
            loop.guarded_steps(1)
            loop.sample_plots()
            loop.publish(force=True)
    elif cmd == "push":
        if loop.halted_reason or loop.rewind.rewound:
            loop.view.notify("Push", "A push acts on the running present: press Reset, or ▶ Play to return to now.")
        else:
            loop.push()
    elif cmd.startswith("download:"):
        loop.view.send_csv(cmd.split(":", 1)[1], loop.plots.csv_text(loop.window_s))


def pause(loop) -> None:
    loop.paused = True
    loop.publish(force=True)


def rewind(loop, cmd: str) -> None:
    rewind_command(loop, cmd)
    loop.publish(force=True)


def resume(loop) -> None:
    loop.rewind.frame = None  # back to the present
    if loop.halted_reason:
        cannot_resume(loop)
        return
    loop.paused = False
    loop.anchor()
    loop.publish(force=True)


def cannot_resume(loop) -> None:
    loop.view.notify("Cannot resume", f"The run halted ({loop.halted_reason}). Press Reset or choose a task "
                                      "to start a new run.")


def pull_input(loop, grab_id, joint, point, target) -> None:
    """A Ctrl-drag on a link (perturb.py): grab ``point`` [m] of Pinocchio joint ``joint``'s link and
    pull it toward ``target`` [m]; ``joint`` None lets go. The ghost feels the same spring."""
    if joint is not None and (loop.halted_reason or loop.rewind.rewound):
        if grab_id != loop._grab:
            loop._grab = grab_id
            loop.view.notify("Pull", "A pull acts on the running present: press Reset, or ▶ Play to return to now.")
        return
    new, loop._grab = grab_id != loop._grab, (grab_id if joint is not None else None)
    robot, reach = loop.settings.robot, reach_of(loop.sim.robot)
    loop._act(lambda sim, a=(robot, reach, joint, point, target, new): pull(sim, *a))
    if loop.ghost.running and loop.ghost.original_from is None:
        push_source(loop.ghost.sim).drag = push_source(loop.sim).drag  # frozen: safe to share
