"""Delay margins without a horizon: the sampled loop linearized at a static hold, Floquet
multipliers along a periodic reference, and the continuous-time limit (issue 19; README, Margins).

One concept per module: ``engine_state`` (the engine's full state as a vector, the loop broken at
the delayed signal), ``settle`` (the static hold), ``jacobian`` (the one-period map's Jacobian),
``eigenloops`` (the broken loop's eigen-loops and gain crossings), ``delay_register`` (the delay
as a shift register), ``linear`` (the static margin), ``continuous`` (dt → 0), ``orbit`` and
``floquet`` (periodic references), ``margin`` (the library call behind ``l1arm margin``).
"""
