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
