"""What the compiled kernels read (csrc/ndarray_args.h): float64 C-contiguous arrays of the expected size.

The classes around the kernels pass their own arrays as they are; an operand from outside that is not
one (a list, a number, a row to broadcast, a view) goes through ``operand`` once and the call is retried.
"""

from __future__ import annotations

import numpy as np


def operand(x, shape: tuple | None = None) -> np.ndarray:
    """x as a C-contiguous float64 array, broadcast to ``shape`` as numpy's arithmetic would (if given);
    x itself when it is one already."""
    a = np.asarray(x, dtype=float)
    if shape is not None and a.shape != shape:
        a = np.broadcast_to(a, shape)
    return np.ascontiguousarray(a)
