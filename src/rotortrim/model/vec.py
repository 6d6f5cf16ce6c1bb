"""Three-vectors as tuples for the compiled kernels (no allocation; numba keeps them in registers)."""

from rotortrim._jit import njit


@njit(cache=True, inline="always")
def add(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


@njit(cache=True, inline="always")
def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


@njit(cache=True, inline="always")
def scale(k, a):
    return (k * a[0], k * a[1], k * a[2])


@njit(cache=True, inline="always")
def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@njit(cache=True, inline="always")
def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


@njit(cache=True, inline="always")
def mat_vec(m, off, v):
    """``C @ v`` for a row-major 3x3 matrix stored in ``m[off:off+9]``."""
    return (
        m[off] * v[0] + m[off + 1] * v[1] + m[off + 2] * v[2],
        m[off + 3] * v[0] + m[off + 4] * v[1] + m[off + 5] * v[2],
        m[off + 6] * v[0] + m[off + 7] * v[1] + m[off + 8] * v[2],
    )


@njit(cache=True, inline="always")
def mat_t_vec(m, off, v):
    """``C.T @ v`` for a row-major 3x3 matrix stored in ``m[off:off+9]``."""
    return (
        m[off] * v[0] + m[off + 3] * v[1] + m[off + 6] * v[2],
        m[off + 1] * v[0] + m[off + 4] * v[1] + m[off + 7] * v[2],
        m[off + 2] * v[0] + m[off + 5] * v[1] + m[off + 8] * v[2],
    )
