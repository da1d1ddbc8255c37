"""The compiled kernels of the single-run path (docs/measurements.md#single-run-speed); the rest is pyproject.toml.

Built by ``pip install -e .`` (./scripts/setup) with the machine's C compiler. ``-ffp-contract=off``
keeps every multiply and add a separate IEEE operation (no fused multiply-add), so a kernel's bits
are those of the numpy expressions it replaces, on any x86-64 or arm64 machine.
"""

import numpy as np
from setuptools import Extension, setup

_ARGS = ["-O2", "-ffp-contract=off", "-fno-fast-math", "-std=c11"]


def _kernel(name: str, source: str) -> Extension:
    return Extension(name, [f"csrc/{source}"], include_dirs=[np.get_include(), "csrc"], extra_compile_args=_ARGS,
                     depends=["csrc/ndarray_args.h"])


setup(ext_modules=[
    _kernel("controllers._l1_kernel", "l1_kernel.c"),
    _kernel("controllers._reference_kernel", "reference_kernel.c"),
    _kernel("controllers._dls_kernel", "dls_kernel.c"),
    _kernel("controllers._filter_kernel", "filter_kernel.c"),
    _kernel("robots._plant_kernel", "plant_kernel.c"),
    _kernel("app.sim._period_kernel", "period_kernel.c"),
    _kernel("app.sim._interaction_kernel", "interaction_kernel.c"),
])
