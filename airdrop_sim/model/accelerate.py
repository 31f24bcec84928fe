"""The kernel compiled with numba, from the very same source as ``kernel``.

Each kernel function is re-created over a copy of the kernel module's globals in which
every kernel function name points at its compiled twin, then handed to ``numba.njit``.
The plain functions in ``kernel`` stay untouched: they are the pure-numpy path, and a
test checks that both paths agree.  If numba is missing or fails to compile, callers
get the numpy path and ``COMPILED`` says so (``AIRDROP_NO_NUMBA=1`` forces it).
"""

from __future__ import annotations

import os
import types
import warnings

from airdrop_sim.model import kernel

_FUNCTIONS = ('cross', 'skew', 'mm3', 'mv3', 'mtv3', 'solve_in_place', 'quat_to_dcm', 'quat_rate', 'relative_rotation_vector',
              'canopy_air_loads', 'canopy_constants', 'rhs_core', 'rhs_into', 'normalise_quaternions', 'rk4_step',
              'rk4_steps')


class _Namespace:
    def __init__(self, funcs):
        self.__dict__.update(funcs)


def _compile():
    import numba

    scope = dict(vars(kernel))
    compiled = {}
    for name in _FUNCTIONS:
        src = getattr(kernel, name)
        clone = types.FunctionType(src.__code__, scope, name, src.__defaults__)
        clone.__qualname__ = src.__qualname__
        clone.__module__ = src.__module__
        jitted = numba.njit(cache=True, error_model='numpy')(clone)
        scope[name] = jitted
        compiled[name] = jitted
    return _Namespace(compiled)


def _numpy():
    return _Namespace({name: getattr(kernel, name) for name in _FUNCTIONS})


NUMPY = _numpy()
COMPILED = None
if os.environ.get('AIRDROP_NO_NUMBA', '') not in ('1', 'true', 'yes'):
    try:
        COMPILED = _compile()
    except ImportError:
        COMPILED = None
    except Exception as err:  # a numba typing error must not take the simulator down
        warnings.warn(f'numba kernel unavailable, using the numpy path: {err}')
        COMPILED = None


def best():
    """The compiled kernel when available, else the numpy one."""
    return COMPILED if COMPILED is not None else NUMPY
