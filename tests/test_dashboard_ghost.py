"""The ghost controller: a second Simulation stepped in lockstep with the main run."""

import math

import numpy as np
import pytest

from app.dashboard.ghost import GhostSettings
from app.dashboard.loop import NullView
from app.dashboard.allowed_values import RefusedValue
from app.dashboard.controller_settings import CONTROLLER_GAINS, GAINS_BY_TYPE, ControllerSettings
from controllers import CONTROLLER_TYPES
from tests.headless_loop import headless, run
from tests.viser_client import ViserTestClient, wait_for


def _ghost(loop, on: bool | None = None, **controller) -> None:
    """Hand ghost settings over as the ghost folder does ("ghost.on", the whole "ghost.controller"),
    and apply them (between periods)."""
    if on is not None:
        loop.inbox.put("ghost.on", on)
    if controller:
        loop.inbox.put("ghost.controller", loop.ghost.settings.controller.with_(**controller))
    loop.apply_pending()


def _state(sim) -> dict:
    """Every array of a run's state the next period depends on (plant, controller, delay line,
    noise stream, task), by name."""
    e = sim.engine
    out = {"t": np.array(sim.t), "k": np.array(sim.k), "q": e.plant.q, "v": e.plant.v, "u_prev": e._u_prev,
           "delay": e.delay._buf, "noise": e.noise.value,
           "rng": np.frombuffer(repr(e.noise.rngs[0].bit_generator.state).encode(), dtype=np.uint8)}
    out.update({f"controller.{k}": v for k, v in vars(e.controller).items() if isinstance(v, np.ndarray)})
    task = sim.task
    out.update({f"task.{k}": v for k, v in vars(task).items() if isinstance(v, np.ndarray)})
    sup = sim.supervisor  # None in trajectory tracking
    out["supervisor"] = np.frombuffer(repr(None if sup is None else (sup.mode, sup.log)).encode(), dtype=np.uint8)
    return out


def _assert_same_state(a, b) -> None:
    sa, sb = _state(a), _state(b)
    assert sa.keys() == sb.keys()
    different = [k for k in sa if not np.array_equal(sa[k], sb[k])]
    assert different == []


def test_drag_gives_the_ghost_exactly_the_wrist_positions_the_main_run_gets(dash):
    """Through the server, ghost on in drag mode: every wrist position a drag hands over (clamped ones
    included) reaches the ghost's task exactly as it reaches the main run's; the ghost has its own task,
    supervisor and force sensor, and its torque and error are dashed series in the live plots."""
    c = ViserTestClient(dash.port)
    loop = dash.loop
    try:
        c.until(lambda m: m.get("type") == "ReplayDoneMessage")
        c.set_gui("Ghost on", True)
        assert wait_for(lambda: loop.ghost.running and dash.plots.ghost)
        got = {"main": [], "ghost": []}
        for key, task in (("main", loop.sim.task), ("ghost", loop.ghost.sim.task)):
            task.set_wrist = lambda p, keep=task.set_wrist, key=key: (got[key].append(np.array(p)), keep(p))[1]
        sent = [(0.30, 0.05, 0.20), (0.28, 0.10, 0.25), (9.0, 0.0, 0.2), (0.25, -0.05, 0.30)]  # 9 m: clamped
        lo, hi = dash.scene.wrist_box
        for p in sent:  # each one taken before the next is sent (the inbox keeps only the last wrist)
            c.send({"type": "TransformControlsUpdateMessage", "name": "/wrist_target",
                    "wxyz": (1.0, 0.0, 0.0, 0.0), "position": p, "owner": ""})
            assert wait_for(lambda p=p: len(got["ghost"]) > 0 and np.allclose(got["ghost"][-1], np.clip(p, lo, hi)))
        assert len(got["main"]) == len(got["ghost"]) >= len(sent)
        assert all(np.array_equal(a, b) for a, b in zip(got["main"], got["ghost"]))
        assert max(p[0] for p in got["main"]) == pytest.approx(dash.scene.wrist_box[1][0])  # the clamped one
        main, ghost = loop.sim, loop.ghost.sim
        assert ghost.task is not main.task and ghost.supervisor is not main.supervisor
        assert ghost.task.estimator is not main.task.estimator and ghost.task.generator is not main.task.generator
        u_series = [s["label"] for s in dash.plots.handles["u"].series]
        assert u_series[1:] == ["u1", "u2", "u3", "g1", "g2", "g3"]
        assert all(s.get("dash") for s in dash.plots.handles["u"].series[4:])
        e_series = [s["label"] for s in dash.plots.handles["error"].series]
        assert e_series[1:] == ["e1", "e2", "e3", "g1", "g2", "g3"]
        assert wait_for(lambda: np.isfinite(np.asarray(dash.plots.handles["u"].data[4])[-1]))  # the ghost's u is sent
    finally:
        c.close()


def test_ghost_widgets_refuse_bad_values_and_write_the_good_one_back(dash):
    """NaN for the ghost's Γ, an unknown type and the string "false" for Ghost on are refused: the ghost
    keeps its settings and the widgets show the last good values; 1e9 for ωc is clamped to 40."""
    c = ViserTestClient(dash.port)
    try:
        c.until(lambda m: m.get("type") == "ReplayDoneMessage")
        c.set_gui("Ghost on", True)
        assert wait_for(lambda: dash.loop.ghost.running)
        c.set_gui("Ghost log10 Γ", math.nan)
        c.set_gui("Ghost type", "banana")
        c.set_gui("Ghost on", "false")
        c.set_gui("Ghost ωc [rad/s]", 1e9)
        assert wait_for(lambda: dash.loop.ghost.settings.controller.omega_c == 40.0)
        panel = dash.panel.ghost
        assert wait_for(lambda: panel.refused == 2)  # "false" is dropped before viser casts it (viser_internals)
        assert dash.loop.ghost.settings == GhostSettings(on=True, controller=ControllerSettings("pd", omega_c=40.0))
        folder = panel.controller
        assert folder.handles["log10_gamma"].value == 5.0 and folder.handles["controller_type"].value == "pd"
        assert folder.handles["omega_c"].value == 40.0 and panel.on.value is True
    finally:
        c.close()


def test_ghost_on_off_and_type_changes_leave_the_main_run_bitwise_untouched():
    """The same main run with and without a ghost turned on, retyped (pd → mrac → l1), retuned and turned
    off and on, stepped the same number of periods (wrist dragged and noise on in both): the same
    Simulation object, and every state array bitwise equal."""
    with_ghost, alone = headless(noise=0.05), headless(noise=0.05)
    sim = with_ghost.sim
    steps = [dict(on=True), dict(controller_type="mrac"), dict(log10_gamma=3.0, omega_c=20.0),
             dict(on=False), dict(on=True, controller_type="l1"), dict(controller_type="reference-system")]
    for i, change in enumerate(steps):
        for loop in (with_ghost, alone):
            loop.inbox.put("wrist", np.array([0.25, 0.02 * i, 0.3]))
            loop.apply_pending()
            run(loop, 0.4 if i else 4.2)  # past the 4 s initialisation first: the supervisor runs
        _ghost(with_ghost, **change)
    run(with_ghost, 0.5)
    run(alone, 0.5)
    assert with_ghost.sim is sim and with_ghost.ghost.sim.controller.kind == "reference-system"
    assert with_ghost.ghost.sim.k == sim.k
    _assert_same_state(sim, alone.sim)


@pytest.mark.parametrize("mode", ["sinusoid", "drag"])
def test_a_ghost_with_the_main_controller_runs_bit_for_bit_as_the_main_run(mode):
    """Ghost of the main's type and gains, from Reset and turned on mid-run, with velocity noise, base
    motion and a 20 ms delay ramped in live (drag: a dragged wrist too): its trajectory is the main run's
    bit for bit, so both see the same reference, noise stream, base motion, delay and wrist."""
    loop = headless(mode=mode, controller_type="l1", noise=0.1, base_motion=True)
    _ghost(loop, on=True, controller_type="l1")
    loop.inbox.command("reset")
    loop.apply_pending()
    run(loop, 0.5)
    loop.inbox.put("delay_ms", 20.0)
    loop.inbox.put("wrist", np.array([0.2, 0.1, 0.3]))
    loop.apply_pending()
    run(loop, 1.5)
    _assert_same_state(loop.sim, loop.ghost.sim)
    win = loop.plots.window(10.0, None)
    assert np.array_equal(win["ghost_u"], win["u"])
    # the ring's q − qd in float64, rounded once to float32, against two float32 columns subtracted
    np.testing.assert_allclose(win["ghost_e"], win["q"] - win["qd"], rtol=0.0, atol=1e-6)
    _ghost(loop, on=False)
    _ghost(loop, on=True)  # mid-run: a fork of the main run
    run(loop, 1.0)
    assert loop.sim.delay_steps == loop.ghost.sim.delay_steps == 20
    _assert_same_state(loop.sim, loop.ghost.sim)


def test_a_pd_ghost_feels_the_same_reference_and_noise_with_its_own_controller():
    """Sinusoid with velocity noise, ghost pd beside l1: every period the ghost's qd and noise sample are
    the main run's, while its q (sagging without adaptation) is not."""
    loop = headless(mode="sinusoid", noise=0.1)
    _ghost(loop, on=True, controller_type="pd")
    for _ in range(50):
        run(loop, 0.02)
        main, ghost = loop.sim, loop.ghost.sim
        assert main.t == ghost.t
        assert np.array_equal(main.last.qd, ghost.last.qd)
        assert np.array_equal(main.engine.noise.value, ghost.engine.noise.value)
    assert np.max(np.abs(main.plant.q - ghost.plant.q)) > 0.1


class _Notes(NullView):
    def __init__(self):
        self.notes = []

    def notify(self, title, body, error=False, client_id=None):
        self.notes.append((title, body, error))


def test_a_diverging_ghost_freezes_says_so_and_the_main_run_goes_on():
    """Ghost mrac at Γ = 1e7 diverges: it freezes at its last finite pose, the note and a (non-halting)
    notification say why, its plot samples become gaps, and the main run goes on; a new type restarts
    the ghost from the main run's present state."""
    loop = headless(mode="sinusoid")
    loop.view = view = _Notes()
    _ghost(loop, on=True, controller_type="mrac", log10_gamma=7.0)
    run(loop, 5.0)
    ghost = loop.ghost
    assert ghost.frozen_reason.startswith("diverged at t = ")
    assert "Ghost frozen" in ghost.note(loop.sim) and ghost.frozen_reason in ghost.note(loop.sim)
    assert loop.status_lines()[2] == f"ghost frozen (mrac): {ghost.frozen_reason}"
    assert [n[0] for n in view.notes] == ["Ghost frozen"] and not view.notes[0][2]
    assert loop.sim.status == "ok" and not loop.halted_reason and not loop.paused and loop.sim.t == pytest.approx(5.0)
    assert ghost.sim.k < loop.sim.k and np.all(np.isfinite(ghost.q_pin))
    assert np.all(np.isnan(loop.plots.window(0.5)["ghost_u"]))
    _ghost(loop, controller_type="l1", log10_gamma=5.0)
    assert ghost.running and ghost.sim.k == loop.sim.k and ghost.sim.controller.kind == "l1"
    run(loop, 1.0)
    assert ghost.running and not np.any(np.isnan(loop.plots.window(0.5)["ghost_u"]))


def test_reset_and_a_new_task_or_robot_restart_the_ghost_with_the_main_run():
    """Reset, a new task and a new robot rebuild the ghost with the main run: a fresh run at t = 0 of the
    new task on the new robot, with the ghost's controller; off stays off."""
    loop = headless(mode="sinusoid")
    _ghost(loop, on=True, controller_type="pd")
    run(loop, 1.0)
    for put in ({}, {"mode": "step"}, {"robot": "ur5"}):
        old = loop.ghost.sim
        for key, value in put.items():
            loop.inbox.put(key, value)
        if not put:
            loop.inbox.command("reset")
        loop.apply_pending()
        ghost = loop.ghost.sim
        assert ghost is not old and ghost.t == loop.sim.t == 0.0 and ghost.controller.kind == "pd"
        assert ghost.robot is loop.sim.robot and ghost.scenario.reference == loop.sim.scenario.reference
        run(loop, 0.3)
    _ghost(loop, on=False)
    loop.inbox.command("reset")
    loop.apply_pending()
    assert loop.ghost.sim is None and loop.ghost.q_pin is None


def test_controller_and_ghost_settings_refuse_values_outside_the_panel():
    """ControllerSettings and GhostSettings say what they expected and what came: an unknown type, an
    unknown regressor, Γ outside 1e2…1e7, a string for a gain, a non-bool on."""
    for make, message in (
            (lambda: ControllerSettings("banana"), "controller_type: expected one of " + " | ".join(CONTROLLER_TYPES)
             + ", got 'banana'"),
            (lambda: ControllerSettings(regressor="best"), "regressor: expected one of running-max | instantaneous, "
                                                           "got 'best'"),
            (lambda: ControllerSettings(log10_gamma=9.0), "log10_gamma: expected a number in [2, 7], got 9.0"),
            (lambda: ControllerSettings(k_d="5"), "k_d: expected a number in [0.5, 20], got '5'"),
            (lambda: GhostSettings(on="yes"), "ghost on: expected true or false, got 'yes'")):
        with pytest.raises(RefusedValue) as err:
            make()
        assert str(err.value) == message


def test_every_controller_type_is_offered_for_the_ghost_with_only_its_own_gains(dash):
    """The ghost's type choice is the main one's (the controller types the CLI offers); each gain
    shows where the main folder shows it (the gains the type uses: ``GAINS_BY_TYPE``), and the
    gains only while the ghost is on."""
    panel, main = dash.panel.ghost, dash.panel
    ghost_widgets, main_widgets = panel.controller.handles, main.controller.handles
    assert type(panel.controller) is type(main.controller)  # one folder class, built twice
    assert ghost_widgets["controller_type"].options == main_widgets["controller_type"].options
    assert not any(ghost_widgets[k].visible for k in CONTROLLER_GAINS)
    for kind in main_widgets["controller_type"].options:
        panel.show_for(GhostSettings(on=True, controller=ControllerSettings(kind)))
        main.show_for(dash.loop.settings.with_(controller_type=kind))
        for key in CONTROLLER_GAINS:
            assert ghost_widgets[key].visible == main_widgets[key].visible == (key in GAINS_BY_TYPE[kind]), (kind, key)
