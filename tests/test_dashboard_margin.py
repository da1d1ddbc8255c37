"""The live delay margin: the service's number is the CLI's, a setting change cancels and never shows a stale value,
a crashed worker is a message, and the label through a real server."""

from __future__ import annotations

import dataclasses
import json
import math
import os
import re
from pathlib import Path

import pytest

from app.analysis.critical_search import with_delay
from app.cli import main as cli_main
from app.config import load_scenario
from app.dashboard.live_scenario import scenario_for
from app.dashboard.margin.service import MarginService
from app.dashboard.margin.job import MarginJob, margin_key
from app.dashboard.margin.view import gamma_text, margin_text, settings_text
from app.dashboard.margin.map import load_margin_map, marker_fraction
from app.dashboard.allowed_values import CHOICES, MODES, RANGES
from app.dashboard.controller_settings import CONTROLLER_FIELDS, ControllerSettings
from app.dashboard.settings import Settings
from tests import margin_stubs
from tests.margin_stubs import CHEAP, cheap_job
from tests.viser_client import ViserTestClient, free_port, wait_for

class Recorder:
    """on_change: every state shown, with the job current in the service when it was shown."""

    def __init__(self):
        self.service = None
        self.shown = []

    def __call__(self, state):
        current = self.service.current_job  # on_change runs under the service's lock
        self.shown.append((state, None if current is None else current.key))


def _service(job_for=cheap_job, search_fn=None, debounce_s=0.5):
    rec = Recorder()
    kwargs = {} if search_fn is None else {"search_fn": search_fn}
    rec.service = MarginService(rec, job_for, debounce_s=debounce_s, **kwargs).start()
    return rec.service, rec


def _other(settings: Settings, name: str):
    """Another valid value of one setting."""
    v = getattr(settings.controller if name in CONTROLLER_FIELDS else settings, name)
    if name in RANGES:
        r = RANGES[name]
        return r.high if v != r.high else r.low
    if isinstance(v, bool):
        return not v
    choices = ("paper-arm", "ur5") if name == "robot" else CHOICES[name] if name in CHOICES else None
    return next(c for c in choices if c != v)


@pytest.mark.parametrize("mode", MODES)
def test_the_margin_key_is_exactly_what_the_searched_scenario_reads(mode):
    """Changing one setting changes the margin's key iff it changes the scenario searched (delay zeroed):
    the delay, speed and plot window never restart a search; every setting that changes the margin does."""
    base = Settings(mode=mode)
    searched = lambda s: with_delay(scenario_for(s), 0.0, 3.0)  # noqa: E731
    names = [f.name for f in dataclasses.fields(Settings) if f.name not in ("mode", "controller")]
    for name in names + [f.name for f in dataclasses.fields(ControllerSettings)]:  # each controller field too
        changed = base.with_(**{name: _other(base, name)})
        assert (margin_key(changed) != margin_key(base)) == (searched(changed) != searched(base)), name
    for name in ("delay_ms", "speed"):
        assert margin_key(base.with_(**{name: _other(base, name)})) == margin_key(base)


#: the --set values that make `l1arm critical-delay MODE` search the dashboard's scenario (its switching rule)
CLI_SETS = {"sinusoid": ["controller.gamma=1e5", "controller.omega_c=12"],
            "drag": ["controller.gamma=1e5", "controller.omega_c=12", "switching.hysteresis=0.9",
                     "switching.min_dwell=0.5"]}


@pytest.mark.parametrize("mode", ["sinusoid", "drag"])
def test_service_margin_equals_l1arm_critical_delay(mode, capsys):
    """The margin the service shows for a panel state is what `l1arm critical-delay MODE --horizon H --json` prints
    for the same scenario and search (bracket search for the sinusoid, bisection of single runs for the drag task)."""
    settings = Settings(mode=mode).with_(log10_gamma=5.0, omega_c=12.0)
    c = CHEAP[mode]
    sets = [a for kv in CLI_SETS[mode] for a in ("--set", kv)]
    assert cheap_job(settings).scenario() == with_delay(load_scenario(mode, CLI_SETS[mode]), 0.0, c["horizon_s"])
    service, rec = _service(debounce_s=0.0)
    try:
        service.request(settings)
        assert wait_for(lambda: service.state.status in ("done", "failed"), timeout=60)
    finally:
        service.stop()
    state = service.state
    assert state.status == "done", state.reason
    assert cli_main(["critical-delay", mode, *sets, "--horizon", str(c["horizon_s"]), "--resolution",
                     str(c["resolution_s"]), "--max", str(c["high_s"]), "--json"]) == 0
    cli = json.loads(capsys.readouterr().out)
    assert cli["unbounded_min"] is not None  # a real boundary inside the bracket, not "bounded everywhere"
    assert (state.bounded_max_s, state.unbounded_min_s) == pytest.approx((cli["bounded_max"], cli["unbounded_min"]),
                                                                         abs=1e-12)
    assert f"≈ {cli['bounded_max'] * 1e3:.0f} ms" in margin_text(state, state.finished_at)


def test_a_setting_change_cancels_the_running_search_and_no_stale_value_is_shown():
    """Γ changed while a search runs: that worker process is terminated, the label says "computing…" for the new Γ at
    once, and every number ever shown was for the settings in force when it was shown (its label names them)."""
    slow = lambda s: MarginJob.for_settings(s, horizon_s=30.0) if s.controller.log10_gamma == 5.0 else cheap_job(s)  # noqa: E731
    a, b = Settings(mode="sinusoid"), Settings(mode="sinusoid").with_(log10_gamma=6.0)
    service, rec = _service(job_for=slow, debounce_s=0.2)
    try:
        service.request(a)
        assert wait_for(lambda: service.running_process is not None, timeout=10)
        first = service.running_process
        service.request(b)
        assert service.state.status == "computing" and service.state.job.settings == b
        assert "computing… (Γ = 1e6" in margin_text(service.state, 0.0)
        assert wait_for(lambda: not first.is_alive(), timeout=5) and first.exitcode != 0
        assert wait_for(lambda: service.state.status == "done", timeout=60)
    finally:
        service.stop()
    assert service.cancelled == 1 and service.started == 2
    assert service.state.job.settings == b and "Γ = 1e6" in margin_text(service.state, 0.0)
    for state, current in rec.shown:
        if state.status != "idle":
            assert state.job.key == current  # never a state of settings no longer in force
    assert [s.job.settings.controller.log10_gamma for s, _ in rec.shown if s.status == "done"] == [6.0] * sum(
        1 for s, _ in rec.shown if s.status == "done")


def test_a_burst_of_changes_starts_one_search(monkeypatch):
    """Ten Γ values in a row within the debounce start one search (for the last), not ten, in a process at the
    server's niceness + 10 from the moment it exists (the real rule: conftest runs the tests' workers un-niced)."""
    from app.dashboard.margin import service as service_module, worker

    monkeypatch.setattr(service_module, "worker_niceness", worker.worker_niceness)
    service, rec = _service(search_fn=margin_stubs.never_ends, debounce_s=0.5)
    try:
        for k in range(10):
            service.request(Settings(mode="sinusoid").with_(log10_gamma=3.0 + 0.1 * k))
        assert wait_for(lambda: service.running_process is not None, timeout=10)
        assert service.started == 1 and service.state.job.settings.controller.log10_gamma == pytest.approx(3.9)
        process = service.running_process
        assert os.getpriority(os.PRIO_PROCESS, process.pid) == min(19, os.getpriority(os.PRIO_PROCESS, 0) + 10)
    finally:
        service.stop()
    assert not process.is_alive()  # stop() ends the worker too


@pytest.mark.parametrize("stub,reason", [(margin_stubs.raises, "RuntimeError: boom: the search broke"),
                                         (margin_stubs.dies, "the worker exited with code 3 before answering")])
def test_a_crashed_worker_shows_failed_with_its_reason(stub, reason):
    """A search that raises, or a worker that dies, is "margin: failed (reason)"; the service takes the next request."""
    service, rec = _service(search_fn=stub, debounce_s=0.0)
    try:
        service.request(Settings(mode="sinusoid"))
        assert wait_for(lambda: service.state.status == "failed", timeout=30)
        assert margin_text(service.state, 0.0).startswith(f"margin: failed ({reason})")
        service.request(Settings(mode="sinusoid").with_(omega_c=8.0))
        assert service.state.status == "computing"
    finally:
        service.stop()


def test_settings_the_scenario_refuses_show_failed_for_them():
    """A panel state whose scenario cannot be built (an unknown robot) is "margin: failed (reason)", no process runs."""
    service, rec = _service(debounce_s=0.0)
    try:
        service.request(Settings(mode="sinusoid", robot="no-such-robot"))
        assert wait_for(lambda: service.state.status == "failed", timeout=10)
    finally:
        service.stop()
    assert service.started == 0 and "unknown robot 'no-such-robot'" in margin_text(service.state, 0.0)
    assert margin_text(service.state, 0.0).startswith("margin: failed (")


def test_label_names_the_settings_and_the_task():
    """The label says Γ as 1e5, ωc, the controller, the task (drag: without the drag) and the horizon."""
    job = MarginJob.for_settings(Settings(mode="drag", robot="ur5", noise=0.05, applies_to="total"))
    text = settings_text(job)
    assert text == ("Γ = 1e5, ωc = 12, l1, drag task (wrist held), ur5, "
                    "noise 0.05 rad/s, delay on the total part, 20 s horizon")
    assert settings_text(MarginJob.for_settings(Settings(mode="switching", f_cr=0.1, paper_rule=True))).endswith(
        "the scripted switching run, F_cr = 0.1 N, V_cr = 0.05 m/s, the paper's switching rule, 20 s horizon")
    assert gamma_text(10 ** 5.5) == "3.16e5" and gamma_text(100.0) == "1e2"
    assert not math.isnan(job.horizon_s)


def test_margin_label_through_the_server(dash):
    """After load the browser's margin label shows a number for the settings in force (Γ = 1e5, drag task); after Γ is
    set to 1e6 it shows "computing… (Γ = 1e6" and then a number for Γ = 1e6; the delay slider gets a "margin" mark."""
    c = ViserTestClient(dash.port)
    try:
        uuid = dash.panel.margin_label._impl.uuid
        number = lambda g: lambda m: m.get("uuid") == uuid and any(  # noqa: E731
            re.match(r"delay margin ≈? ?[0-9]+ ms", t) and f"(Γ = {g}," in t and "drag task" in t
            for t in _label_texts_of(m))
        c.until(number("1e5"), timeout=60)
        c.set_gui("log10 Γ", 6.0)
        c.until(lambda m: m.get("uuid") == uuid and any("computing… (Γ = 1e6," in t for t in _label_texts_of(m)),
                timeout=10)
        label = c.until(number("1e6"), timeout=60)
        slider = dash.panel.delay._impl.uuid
        # the slider's marks are written after the label: they may come in a later frame
        start = next(i for i, k in enumerate(c.messages) if k is label)

        def marks():
            return [m["updates"]["_marks"] for m in c.messages[start:]
                    if m.get("uuid") == slider and "_marks" in (m.get("updates") or {})]

        def marks_came() -> bool:
            c.pump(0.1)
            return bool(marks())

        assert marks() or wait_for(marks_came, timeout=10)
        assert any(mk["label"] == "margin" for mk in marks()[-1])
    finally:
        c.close()


def _label_texts_of(m: dict) -> list[str]:
    props = m.get("props") or m.get("updates") or {}
    return [props["_markdown"]] if "_markdown" in props else []


# -- --margin-map ------------------------------------------------------------------------------------------------------
STUDIES = Path(__file__).resolve().parent.parent / "reproduce" / "studies"  # real `l1arm sweep --out` folders
MARGIN_MAP = STUDIES / "margin-map"


@pytest.mark.parametrize("folder,expected", [
    ("missing", "expected the folder of `l1arm sweep margin-map --out DIR`, got no such folder"),
    ("a-file", "expected the folder of `l1arm sweep margin-map --out DIR`, got a file"),
    ("empty", "expected results.csv in it (what `l1arm sweep --out` writes), got no results"),
    (STUDIES / "noise-monte-carlo", "expected the columns controller.gamma, controller.omega_c, critical_delay, "
                                    "got no controller.gamma, controller.omega_c, critical_delay among"),
    (STUDIES / "margin-vs-gamma", "got no controller.omega_c among"),
])
def test_a_bad_margin_map_folder_is_a_one_line_error(folder, expected, tmp_path, capsys):
    """`l1arm dashboard --margin-map DIR` with a missing folder, a file, a folder without results, or a sweep's results
    without the Γ / ωc / critical-delay columns exits 2 with one line naming the path and what was expected."""
    if isinstance(folder, str):
        (tmp_path / "empty").mkdir()
        (tmp_path / "a-file").write_text("x")
        folder = tmp_path / folder
    assert cli_main(["dashboard", "--margin-map", str(folder), "--port", str(free_port())]) == 2
    err = capsys.readouterr().err
    # the path is named (cut at 80 characters by app.errors.quoted: a long temporary folder shows its start)
    assert err.count("\n") == 1 and err.startswith(f"l1arm: error: --margin-map '{str(folder)[:60]}") and expected in err


def test_the_map_is_the_sweeps_grid():
    """The map read from results.csv holds every cell of results.jsonl (the other file the sweep wrote) at its
    (log10 Γ, ωc), and the caption names the scenario and horizon of spec.yaml."""
    m = load_margin_map(MARGIN_MAP)
    rows = [json.loads(line) for line in (MARGIN_MAP / "results.jsonl").read_text().splitlines()]
    assert m.delays_s.size == len(rows) == 36
    _assert_holds(m, rows)
    assert m.caption.startswith("sinusoid, 20 s horizon")


def _assert_holds(m, rows: list[dict]) -> None:
    """Every result row's critical delay sits at its (log10 Γ, ωc) cell of the map."""
    for r in rows:
        i, j = m.omega_cs.index(r["controller.omega_c"]), m.log10_gammas.index(round(math.log10(r["controller.gamma"]), 9))
        assert m.delays_s[i, j] == r["critical_delay"]


def test_marker_position_follows_gamma_and_omega_c():
    """The marker's place on the axes grows with log10 Γ (x) and ωc (y), sits at a cell's centre for a grid point,
    and stays on the edge for a point outside the map."""
    m = load_margin_map(MARGIN_MAP)
    xs = [marker_fraction(m, g, 12.0)[0] for g in (3.0, 4.2, 5.0, 6.0)]
    assert xs == sorted(xs) and len(set(xs)) == 4
    assert marker_fraction(m, 3.0, 6.0) == pytest.approx((0.3 / 3.6, 1.0 / 17))  # cells 3 ± 0.3 of 2.7..6.3, 6 ± 1 of 5..22
    assert marker_fraction(m, 7.0, 40.0) == (1.0, 1.0) and not m.inside(7.0, 40.0)
    assert m.nearest(5.0, 12.0) == m.delays_s[m.omega_cs.index(12.0), m.log10_gammas.index(4.8)]


def test_the_map_marker_moves_when_gamma_changes_through_the_server():
    """With --margin-map the panel shows the map (an <img> of it) and a ring at the current (Γ, ωc); a Γ set from a
    browser moves the ring to that Γ's place and names its cell's delay."""
    from app.dashboard.app import DashboardApp

    m = load_margin_map(MARGIN_MAP)
    app = DashboardApp(Settings(), host="127.0.0.1", port=free_port(), test_mode=True, margin_job=cheap_job,
                       margin_map=m).start()
    c = ViserTestClient(app.port)
    try:
        view = app.margin_map
        assert app.panel.margin_map.visible and "data:image/png;base64," in view.html.content
        assert view.shown == (5.0, 12.0, "drag") and "222 ms here (Γ = 1e5, ωc = 12)" in view.html.content
        assert "another task: this map is for sinusoid, the live label for drag" in view.html.content
        before = _ring_left(view.html.content)
        c.set_gui("log10 Γ", 6.0)
        # the view sets ``shown``, then its page: wait for the page
        assert wait_for(lambda: view.shown == (6.0, 12.0, "drag")
                        and "134 ms here (Γ = 1e6, ωc = 12)" in view.html.content, timeout=10)
        after = _ring_left(view.html.content)
        x0, _, w, _ = view.axes_box
        assert after > before and after == pytest.approx(100 * (x0 + marker_fraction(m, 6.0, 12.0)[0] * w), abs=0.01)
        assert "134 ms here (Γ = 1e6, ωc = 12)" in view.html.content
    finally:
        c.close()
        app.stop()


def _ring_left(page: str) -> float:
    return float(re.search(r"position:absolute;left:([0-9.]+)%", page).group(1))


class _Html:
    def __init__(self, content):
        self.writes = 0
        self._content = content

    @property
    def content(self):
        return self._content

    @content.setter
    def content(self, text):
        self.writes += 1
        self._content = text


class _Gui:
    def add_html(self, content):
        self.html = _Html(content)
        return self.html


class _Folder:
    visible = False

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False


def test_a_burst_of_gamma_values_moves_the_marker_fewer_times_and_ends_on_the_last():
    """Twenty Γ values in a burst update the map's page fewer than twenty times (rate-limited), and the ring ends at
    the last Γ (the trailing update is never lost)."""
    from app.dashboard.margin.map_view import MarginMapView

    m = load_margin_map(MARGIN_MAP)
    gui, folder = _Gui(), _Folder()
    view = MarginMapView(gui, folder, m, Settings())
    try:
        assert folder.visible
        for k in range(20):
            view.show(Settings().with_(log10_gamma=3.0 + 0.15 * k))
        last = 3.0 + 0.15 * 19
        assert wait_for(lambda: view.shown == (last, 12.0, "drag"), timeout=5)
        assert 1 <= gui.html.writes < 20
        x0, _, w, _ = view.axes_box
        assert _ring_left(gui.html.content) == pytest.approx(100 * (x0 + marker_fraction(m, last, 12.0)[0] * w), abs=0.01)
    finally:
        view.stop()


TINY_SPEC = """name: tiny-margin-map
scenario: sinusoid
set: {duration: 2}
grid:
  controller.gamma: {logspace: [4, 5, 2]}
  controller.omega_c: [8, 12]
metrics: [status, critical_delay]
critical_delay: {horizon: 2, resolution: 0.05, max: 0.4}
"""


def test_a_folder_the_sweep_writes_now_loads_as_its_grid(tmp_path, capsys):
    """What today's `l1arm sweep ... --out DIR` writes (a 2 × 2 grid, 2 s horizon) loads as a map holding each row of
    its results.jsonl at its (log10 Γ, ωc): the reader matches the writer, not only the copy in reproduce/."""
    spec = tmp_path / "tiny.yaml"
    spec.write_text(TINY_SPEC)
    assert cli_main(["sweep", str(spec), "--workers", "1", "--out", str(tmp_path / "out")]) == 0
    capsys.readouterr()
    m = load_margin_map(tmp_path / "out")
    rows = [json.loads(line) for line in (tmp_path / "out" / "results.jsonl").read_text().splitlines()]
    assert m.log10_gammas == (4.0, 5.0) and m.omega_cs == (8.0, 12.0) and len(rows) == 4
    _assert_holds(m, rows)
    assert m.caption.startswith("sinusoid, 2 s horizon")
