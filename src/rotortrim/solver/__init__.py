"""Generic hold-mode trim: problem protocol, limited Newton solver, Jacobians, result.

This package knows nothing about rotorcraft. A model plugs in as a
:class:`TrimProblem` (named :class:`Variable` s and :class:`Residual` s and a batch
``evaluate``); :func:`solve` trims it with the procedure of Friedman & Rand
(AIAA 2008-6361): finite-difference Jacobian from one batch of runs per iteration,
scaled SVD Newton step, per-variable step limiter, convergence on the Euclidean norm
of the residuals. The step logic is pluggable: limiters (:data:`LIMITERS`),
globalizations (:data:`GLOBALIZATIONS`), Jacobian updates (:data:`JACOBIAN_UPDATES`) and
finite-difference Jacobians (:data:`JACOBIAN_METHODS`) are registries by name, extended
with :func:`register_limiter`, :func:`register_globalization`,
:func:`register_jacobian_update` and :func:`register_jacobian`.

Examples
--------
>>> import numpy as np
>>> from rotortrim.solver import FunctionProblem, Variable, solve
>>> p = FunctionProblem(lambda x: [x[0] ** 2 - 2.0], [Variable("a", max_step=0.5)], x0=[1.0])
>>> res = solve(p, epsilon=1e-10)
>>> res.success, round(res.x_named["a"], 9)
(True, 1.414213562)
"""

from .jacobian import (
    JACOBIAN_METHODS,
    BroydenUpdate,
    CentralDifference,
    ForwardDifference,
    JacobianStrategy,
    JacobianUpdate,
    NoUpdate,
    ReuseUpdate,
    SecondOrderForwardDifference,
    Stencil,
    estimate_jacobian,
    get_jacobian_strategy,
    register_jacobian,
)
from .newton import (
    GLOBALIZATIONS,
    JACOBIAN_UPDATES,
    LIMITERS,
    NORMS,
    Backtracking,
    Globalization,
    NewtonStep,
    NoGlobalization,
    Point,
    TrimStop,
    limit_step,
    newton_step,
    register_globalization,
    register_jacobian_update,
    register_limiter,
    solve,
)
from .problem import Evaluation, FunctionProblem, Residual, TrimProblem, Variable
from .result import TrimIteration, TrimResult, TrimStatus

__all__ = [
    "GLOBALIZATIONS",
    "JACOBIAN_METHODS",
    "JACOBIAN_UPDATES",
    "LIMITERS",
    "NORMS",
    "Backtracking",
    "BroydenUpdate",
    "CentralDifference",
    "Evaluation",
    "ForwardDifference",
    "FunctionProblem",
    "Globalization",
    "JacobianStrategy",
    "JacobianUpdate",
    "NewtonStep",
    "NoGlobalization",
    "NoUpdate",
    "Point",
    "Residual",
    "ReuseUpdate",
    "SecondOrderForwardDifference",
    "Stencil",
    "TrimIteration",
    "TrimProblem",
    "TrimResult",
    "TrimStatus",
    "TrimStop",
    "Variable",
    "estimate_jacobian",
    "get_jacobian_strategy",
    "limit_step",
    "newton_step",
    "register_globalization",
    "register_jacobian",
    "register_jacobian_update",
    "register_limiter",
    "solve",
]
