"""An aircraft's declared trim set (its ``[trim]`` table) as trim axes, and the checks that it can balance.

The definition names its trim variables (controls, attitudes ``pitch`` / ``roll``, flight-condition
quantities such as ``climb``) and its residuals (averaged accelerations); :func:`axis_specs` maps each name to
what it drives, in the terms of :class:`rotortrim.problems.axes.TrimAxis`. Two checks stop a
configuration that cannot balance before (or, the second, right after the first Jacobian, before any Newton
step) the trim spends its work:

* counts: as many residuals as variables (the loader for a ``[trim]`` table,
  :class:`~rotortrim.problems.rotorcraft.RotorcraftTrim` for axes given in code);
* :func:`dead_variables`: a variable whose column of the first Jacobian is zero moves no residual (a control
  that no rotor's or surface's mixing uses, say); :class:`ConfigurationError` names it.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from rotortrim.aircraft.definition import TRIM_ATTITUDES, Aircraft

#: A trim variable's column of the scaled Jacobian counts as zero below this fraction of the largest column:
#: a variable that drives nothing changes the residuals by exactly 0 (the runs are deterministic), one that
#: drives anything by many orders more than 1e-9 of the strongest (bell206's weakest column, pedal in hover,
#: is about 1e-2 of its strongest).
DEAD_COLUMN_FRACTION = 1e-9


class ConfigurationError(ValueError):
    """A configuration whose trim variables cannot balance its residuals (CLI exit status 2).

    Attributes
    ----------
    variables : tuple of str
        The offending trim variables (empty where the counts differ).
    """

    def __init__(self, message: str, variables: Sequence[str] = ()):
        super().__init__(message)
        self.variables = tuple(variables)


def axis_specs(ac: Aircraft) -> tuple[tuple[tuple[str, str, str, str], ...], tuple[str, ...]]:
    """The trim axes ``(variable, drives, target, balances)`` and the residual names that ``ac`` declares.

    Parameters
    ----------
    ac : Aircraft
        The definition; its :attr:`Aircraft.trim` (validated by the loader) names the variables.

    Returns
    -------
    (tuple of 4-tuples of str, tuple of str)
        Per variable: its name, what it drives (``"control"``, ``"attitude"``, ``"condition"``,
        ``"drivetrain"`` for ``rotor_speed``), the control, attitude state (``theta``, ``phi``), ``omega`` or :class:`~rotortrim.condition.FlightCondition` field
        (``climb_m_s``) it sets, and the residual it mostly balances; then the residuals.
    """
    from rotortrim import signals as S

    controls = {s.name for s in S.CONTROLS}
    specs = []
    for name, bal in zip(ac.trim.variables, ac.trim.balances, strict=True):
        if name in controls:
            specs.append((name, "control", name, bal))
        elif name in TRIM_ATTITUDES:
            specs.append((name, "attitude", TRIM_ATTITUDES[name], bal))
        elif name == S.ROTOR_SPEED.name:  # the drivetrain speed (rotorcraft.ROTOR_SPEED_AXIS)
            specs.append((name, "drivetrain", "omega", bal))
        else:
            sig = S.find(S.CONDITION, name)
            specs.append((name, "condition", sig.key, bal))
    return tuple(specs), tuple(ac.trim.residuals)


def dead_variables(jacobian: np.ndarray, variable_scale: np.ndarray, residual_scale: np.ndarray) -> list[int]:
    """Indices of the trim variables that move no residual: their column of the scaled Jacobian
    ``diag(1/residual_scale) J diag(variable_scale)`` is below :data:`DEAD_COLUMN_FRACTION` of the largest.

    Parameters
    ----------
    jacobian : ndarray, shape (n_residuals, n_variables)
        d(residuals)/d(variables) in the residuals' and variables' units.
    variable_scale : ndarray, shape (n_variables,)
        Each variable's scale (its unit; 5 deg in rad for an angle).
    residual_scale : ndarray, shape (n_residuals,)
        Each residual's scale (its unit).

    Returns
    -------
    list of int
        The dead columns (empty: every variable moves something). A non-finite Jacobian gives none (the
        solver reports it).
    """
    J = np.asarray(jacobian, dtype=float)
    if not np.all(np.isfinite(J)):
        return []
    scaled = J * np.asarray(variable_scale, dtype=float)[None, :] / np.asarray(residual_scale, dtype=float)[:, None]
    norms = np.linalg.norm(scaled, axis=0)
    top = float(norms.max(initial=0.0))
    return [j for j, n in enumerate(norms) if not n > DEAD_COLUMN_FRACTION * top]


def first_jacobian_check(names: Sequence[str], variable_scale, residual_scale, residual_names: Sequence[str],
                         source: str = ""):
    """A solver callback that raises :class:`ConfigurationError` at the first iterate whose record carries a
    Jacobian in which a trim variable moves no residual (:func:`dead_variables`).

    Parameters
    ----------
    names : sequence of str
        The trim variables, in column order.
    variable_scale, residual_scale : array_like
        The variables' and residuals' scales (:func:`dead_variables`).
    residual_names : sequence of str
        The residuals, for the message.
    source : str, optional
        Where the configuration was declared (a file name), for the message.

    Returns
    -------
    callable
        ``check(record)`` for :func:`rotortrim.solver.solve`'s callback (returns False: never stops a trim).
    """
    done = [False]

    def check(rec) -> bool:
        if done[0] or getattr(rec, "jacobian", None) is None:
            return False
        done[0] = True
        dead = dead_variables(rec.jacobian, variable_scale, residual_scale)
        if dead:
            bad = [names[j] for j in dead]
            where = f"{source}: " if source else ""
            raise ConfigurationError(
                f"{where}trim variable{'s' if len(bad) > 1 else ''} {', '.join(bad)} move{'' if len(bad) > 1 else 's'} "
                f"none of the residuals ({', '.join(residual_names)}) in the first Jacobian: nothing in the "
                "aircraft responds to it (a control that no rotor's or surface's mixing uses?); remove it from "
                "[trim] variables or wire it in a mixing matrix", bad)
        return False

    return check
