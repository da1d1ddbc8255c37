import functools
import os

import pytest

from robots import load_robot, robot_names


@functools.lru_cache(maxsize=None)
def cached_robot(name):
    return load_robot(name)


@pytest.fixture(params=robot_names())
def catalog_robot(request):
    return cached_robot(request.param)


@pytest.fixture(autouse=True, scope="session")
def margin_workers_at_the_tests_priority():
    """The dashboards' margin workers run at the test process's own priority. At its niceness + 10 a
    worker gets a few percent of a core on a busy machine, and these tests wait for its answer: what they
    check is the answer and the label. The priority rule itself is checked with the real function
    (tests/test_dashboard_margin.py::test_a_burst_of_changes_starts_one_search)."""
    from unittest import mock

    from app.dashboard.margin import service

    with mock.patch.object(service, "worker_niceness", lambda: os.getpriority(os.PRIO_PROCESS, 0)):
        yield


@pytest.fixture
def paper_arm():
    return cached_robot("paper-arm")


@pytest.fixture
def dash():
    """A dashboard served on 127.0.0.1 (a free port, light rendering, 3 s margin searches), stopped after the test."""
    from app.dashboard.app import DashboardApp  # viser only for the tests that use it
    from app.dashboard.settings import Settings
    from tests.margin_stubs import cheap_job
    from tests.viser_client import free_port

    # the margin's real searches take ~20 s of the second core per dashboard: the shared machine is spared that
    app = DashboardApp(Settings(), host="127.0.0.1", port=free_port(), test_mode=True, margin_job=cheap_job).start()
    yield app
    app.stop()


@pytest.fixture
def dash_client(dash):
    """A headless viser client (tests.viser_client) connected to ``dash``, closed after the test."""
    from tests.viser_client import ViserTestClient

    client = ViserTestClient(dash.port)
    yield client
    client.close()
