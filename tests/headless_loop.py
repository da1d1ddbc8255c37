"""The dashboard's simulation thread without a server or a clock, for tests: it steps as fast as it can."""

from app.dashboard.inbox import Inbox
from app.dashboard.loop import SimulationLoop
from app.dashboard.settings import Settings


def headless(**settings) -> SimulationLoop:
    """A loop of ``Settings().with_(**settings)`` (a controller field's name sets the controller's)."""
    return SimulationLoop(Settings().with_(**settings), Inbox())


def run(loop: SimulationLoop, seconds: float) -> None:
    """Step ``seconds`` of simulated time, sampling the plots as the loop does."""
    for _ in range(int(round(seconds / loop.sim.dt / 10))):
        loop.guarded_steps(10)
        loop.sample_plots()
