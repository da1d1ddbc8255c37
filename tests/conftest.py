import functools

import pytest

from robots import load_robot, robot_names


@functools.lru_cache(maxsize=None)
def cached_robot(name):
    return load_robot(name)


@pytest.fixture(params=robot_names())
def catalog_robot(request):
    return cached_robot(request.param)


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
