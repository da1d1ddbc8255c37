"""The headless viser client of the dashboard tests (app.dashboard.probe_client), a free port, and a poll
whose timeout is counted in expected CPU (app.dashboard.load_deadline), so a busy machine waits longer
instead of failing a healthy dashboard."""

from __future__ import annotations

from app.dashboard.probe_client import ProbeClient as ViserTestClient  # noqa: F401 - the tests' name for it
from app.dashboard.probe_client import free_port  # noqa: F401
from app.dashboard.load_deadline import wait_until as wait_for  # noqa: F401 - the tests' name for it
