"""The kernel compiled with numba, from the very same source as ``kernel``.

Each kernel function is re-created over a copy of the kernel module's globals in which
every kernel function name points at its compiled twin, then handed to ``numba.njit``.
The plain functions in ``kernel`` stay untouched: they are the pure-numpy path, and a
test checks that both paths agree.  If numba is missing or fails to compile, callers
get the numpy path and ``COMPILED`` is None (``AIRDROP_NO_NUMBA=1`` forces it).
Compilation happens on first use, not at import.
"""

from __future__ import annotations

import functools
import os
import types
import warnings

from airdrop_sim.model import kernel

_FUNCTIONS = ('vec', 'add', 'sub', 'scale', 'dot', 'cross', 'mv', 'mtv', 'skew', 'put_product',
              'put_product_t', 'solve_in_place', 'quat_to_dcm', 'quat_rate_into',
              'relative_rotation_vector',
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
        jitted = numba.njit(cache=True)(clone)
        scope[name] = jitted
        compiled[name] = jitted
    return _Namespace(compiled)


def _numpy():
    return _Namespace({name: getattr(kernel, name) for name in _FUNCTIONS})


def _warm_up(ns) -> None:
    """Compile now (numba compiles lazily) on a small well-posed two-body problem."""
    import numpy as np

    from airdrop_sim.model import packed as pk
    from airdrop_sim.model import state as st

    p = np.zeros(pk.PACKED_SIZE)
    p[pk.STRUCT_MASS_AT] = p[pk.PAYLOAD_MASS_AT] = 1.0
    p[pk.STRUCT_CG_AT + 2] = -1.0
    p[pk.PAYLOAD_CG_AT + 2] = 1.0
    p[pk.STRUCT_INERTIA_AT:pk.STRUCT_INERTIA_AT + 9] = np.eye(3).ravel()
    p[pk.PAYLOAD_INERTIA_AT:pk.PAYLOAD_INERTIA_AT + 9] = np.eye(3).ravel()
    p[pk.LINE_LENGTH_AT] = p[pk.GRAVITY_AT] = 1.0
    x = st.make_state([0, 0, 0], [1, 0, 0], [1, 0, 0, 0], [1, 0, 0, 0])
    u = np.zeros(st.CONTROL_SIZE)
    env = st.make_env(1.0)
    ns.rk4_steps(x, u, env, p, 0.01, 1)
    ns.rhs_into(x, u, env, p, np.empty(st.STATE_SIZE), np.empty(pk.AUX_SIZE))


NUMPY = _numpy()


@functools.lru_cache(maxsize=1)
def compiled():
    """The compiled kernel, built on first use (None without numba or if it fails)."""
    if os.environ.get('AIRDROP_NO_NUMBA', '') in ('1', 'true', 'yes'):
        return None
    try:
        ns = _compile()
        _warm_up(ns)
        return ns
    except ImportError:
        return None
    except Exception as err:  # a numba typing error must not take the simulator down
        warnings.warn(f'numba kernel unavailable, using the numpy path: {err}')
        return None


def __getattr__(name):
    # ``accelerate.COMPILED`` compiles on first access, not at import.
    if name == 'COMPILED':
        return compiled()
    raise AttributeError(name)


def best():
    """The compiled kernel when available, else the numpy one."""
    ns = compiled()
    return ns if ns is not None else NUMPY
