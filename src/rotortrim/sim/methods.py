"""The integration methods: explicit Runge-Kutta schemes by their Butcher tableaux, and the codes the
kernels take for them.

Every method is given by its ``A`` stage coefficients and ``B`` weights (the right-hand side does not
depend on time, so the nodes ``c`` are not needed), run by the one stage loop of the kernels
(:func:`rotortrim.sim.kernels.rk_advance`):

    k_i = f(x_n + dt sum_{j<i} A_ij k_j),    x_{n+1} = x_n + dt sum_i B_i k_i

* ``euler``: forward Euler, 1 stage;
* ``rk3``: Bogacki-Shampine third order (MATLAB/Simulink ``ode3``, the paper's solver), 3 stages;
* ``rk4``: classical fourth order, 4 stages.

This module has no kernels (importing it imports no numba); the kernels read :data:`RK_A`, :data:`RK_B`
and :data:`RK_STAGES`, which numba freezes as constants, so it is one of the kernel sources that key
numba's cache (:data:`rotortrim._numba_cache.KERNEL_SOURCES`).
"""

import numpy as np

# name: (A, B), A lower-triangular rows of the stages after the first
TABLEAUX = {
    "euler": ((), (1.0,)),
    "rk3": (((0.5,), (0.0, 0.75)), (2.0 / 9.0, 1.0 / 3.0, 4.0 / 9.0)),
    "rk4": (((0.5,), (0.0, 0.5), (0.0, 0.0, 1.0)), (1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0)),
}
METHODS = {name: m for m, name in enumerate(TABLEAUX)}  # method code passed to the kernels
N_STAGES_MAX = max(len(b) for _, b in TABLEAUX.values())


def _stack_tableaux():
    """The tableaux as zero-padded arrays indexed by method code (numba freezes them as constants)."""
    n = len(TABLEAUX)
    a = np.zeros((n, N_STAGES_MAX, N_STAGES_MAX))
    b = np.zeros((n, N_STAGES_MAX))
    stages = np.zeros(n, dtype=np.int64)
    for m, (rows, weights) in enumerate(TABLEAUX.values()):
        for i, row in enumerate(rows):
            a[m, i + 1, : len(row)] = row
        b[m, : len(weights)] = weights
        stages[m] = len(weights)
    return a, b, stages


RK_A, RK_B, RK_STAGES = _stack_tableaux()
