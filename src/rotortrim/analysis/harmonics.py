"""Harmonic analysis of time histories at multiples of the rotor frequency (vibration, track and balance).

A signal sampled at uniform azimuth steps over whole revolutions of the reference rotor is written as

    x(psi) = x_0 + sum_{n=1..N} (a_n cos(n psi) + b_n sin(n psi)) = x_0 + sum_n A_n cos(n psi - phi_n)

with psi the azimuth of the reference rotor's blade 0 (measured from aft, in the sense of rotation,
docs/conventions.md), A_n = sqrt(a_n^2 + b_n^2) and phi_n = atan2(b_n, a_n): the n/rev component peaks when
blade 0 is at psi = phi_n / n (+ 2 pi k / n). The coefficients are the discrete Fourier transform at the
multiples of the rotor frequency,

    x_0 = (1/K) sum_k x_k,   a_n = (2/K) sum_k x_k cos(n psi_k),   b_n = (2/K) sum_k x_k sin(n psi_k),

over K samples that cover R whole revolutions in equal steps. For such a window these sums are exact for every
harmonic below the Nyquist order (K / R) / 2 (the sampled cosines and sines are orthogonal; a signal with
harmonics above it aliases onto the lower ones, which is why n is checked against it).

A b-bladed rotor with identical blades passes to the fixed frame only the multiples of b/rev of its hub loads
(the steady periodic state is invariant under a rotation by 2 pi / b that relabels the blades); a dissimilar
blade (pitch offset, trim tab, mass) passes every n/rev, 1/rev foremost: the basis of track and balance.

:func:`trim_harmonics` runs a trim's settled state further in hold mode (the body held at the trim, the rotor
turning at the trimmed speed) and analyses its hub loads (each rotor's force and moment on the body, body
axes, the moment about the centre of gravity) and the body accelerations.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from rotortrim import limits
from rotortrim import signals as S
from rotortrim.model import layout as L
from rotortrim.problems.result import RotorcraftTrimResult
from rotortrim.sim.simulator import SimulationResult

__all__ = ["Harmonics", "default_signals", "fourier_coefficients", "history_harmonics", "trim_harmonics"]

_FIELD = {f.name: f for f in S.HARMONIC_FIELDS}
_N, _FREQ, _AMP = _FIELD["n"].key, _FIELD["frequency"].key, _FIELD["amplitude"].key  # n, frequency_Hz, amplitude
_PHASE = _FIELD["phase"].display_key  # phase_deg
_OMEGA = _FIELD["rotor_frequency"].key  # rotor_frequency_rad_s

#: Most revolutions a harmonic analysis may run after a trim (a bound on the work asked for).
MAX_REVOLUTIONS = int(limits.INPUTS["analysis_revolutions"].hi)


def _positive_int(value, name: str, hi: int | None = None) -> int:
    if isinstance(value, bool | np.bool_) or not isinstance(value, numbers.Integral) or value < 1:
        raise ValueError(f"{name} = {value!r}: must be a positive whole number")
    if hi is not None and value > hi:  # type: ignore[operator]  # typeshed's Integral declares no ">" with an int
        raise ValueError(f"{name} = {value!r}: must be at most {hi}")
    return int(value)


def fourier_coefficients(
    samples: np.ndarray, revolutions: int, n_max: int, psi0_rad: float = 0.0
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mean and the cos/sin coefficients of the n/rev harmonics, n = 1..``n_max``, of uniformly sampled data.

    Parameters
    ----------
    samples : array, shape (K,) or (K, m)
        K samples (any unit; one column per signal) at equal azimuth steps covering ``revolutions`` whole
        revolutions: sample k at psi_k = ``psi0_rad`` + 2 pi k ``revolutions`` / K (the sample at the end of
        the window, equal to the first of the next one, is left out).
    revolutions : int
        Whole revolutions the K samples cover (K must be a multiple of it).
    n_max : int
        Highest harmonic order, below the Nyquist order (K / revolutions) / 2.
    psi0_rad : float, optional
        Azimuth [rad] of the first sample (default 0).

    Returns
    -------
    mean : ndarray, shape (m,) (or a float array of shape () for 1-D samples)
        x_0, in the samples' unit.
    a, b : ndarray, shape (n_max, m) (or (n_max,))
        Coefficients of cos(n psi) and sin(n psi), n = 1..n_max, in the samples' unit.

    Raises ``ValueError`` for a non-positive or non-integer ``revolutions`` or ``n_max``, a sample count that
    is not a whole number of samples per revolution, an ``n_max`` at or above the Nyquist order, or
    non-finite samples.
    """
    x = np.asarray(samples, dtype=float)
    if x.ndim not in (1, 2) or x.shape[0] < 1:
        raise ValueError(f"samples of shape {x.shape}: expected (K,) or (K, m) with K >= 1")
    revolutions = _positive_int(revolutions, "revolutions")
    n_max = _positive_int(n_max, "n")
    k = x.shape[0]
    if k % revolutions:
        raise ValueError(f"{k} samples over {revolutions} revolutions: not a whole number of samples per revolution")
    per_rev = k // revolutions
    if 2 * n_max >= per_rev:
        raise ValueError(f"n = {n_max}: must be below the Nyquist order {per_rev / 2:g} of {per_rev} samples per "
                         f"revolution (at most {(per_rev - 1) // 2})")
    if not np.all(np.isfinite(x)):
        raise ValueError("samples hold non-finite values")
    psi = psi0_rad + 2.0 * math.pi * revolutions * np.arange(k) / k
    orders = np.arange(1, n_max + 1)
    arg = np.outer(orders, psi)  # (n_max, K)
    mean = x.mean(axis=0)
    a = (2.0 / k) * (np.cos(arg) @ x)
    b = (2.0 / k) * (np.sin(arg) @ x)
    return mean, a, b


@dataclass(frozen=True)
class Harmonics:
    """Mean and n/rev harmonics of signals over whole revolutions: x = mean + sum_n A_n cos(n psi - phi_n).

    Attributes
    ----------
    signals : tuple of Signal
        The signals analysed (names and SI units from :mod:`rotortrim.signals`).
    mean : ndarray, shape (m,)
        Mean of each signal over the window, in its SI unit.
    cos, sin : ndarray, shape (N, m)
        Coefficients a_n, b_n of cos(n psi) and sin(n psi), n = 1..N, in each signal's SI unit.
    rotor : str
        The reference rotor whose blade 0 gives psi.
    rotor_frequency_rad_s : float
        Its rotational speed Omega [rad/s] (the 1/rev frequency is Omega / 2 pi [Hz]).
    revolutions : int
        Whole revolutions analysed.
    samples_per_rev : int
        Samples per revolution.
    """

    signals: tuple[S.Signal, ...]
    mean: np.ndarray
    cos: np.ndarray
    sin: np.ndarray
    rotor: str
    rotor_frequency_rad_s: float
    revolutions: int
    samples_per_rev: int

    @property
    def orders(self) -> np.ndarray:
        """The harmonic orders n = 1..N (multiples of the rotor frequency)."""
        return np.arange(1, self.cos.shape[0] + 1)

    @property
    def amplitude(self) -> np.ndarray:
        """A_n = sqrt(a_n^2 + b_n^2), shape (N, m), in each signal's SI unit."""
        return np.hypot(self.cos, self.sin)

    @property
    def phase_rad(self) -> np.ndarray:
        """phi_n = atan2(b_n, a_n) [rad], shape (N, m): the n/rev component is A_n cos(n psi - phi_n)."""
        return np.arctan2(self.sin, self.cos)

    def _column(self, name: str) -> int:
        return self.signals.index(S.find(self.signals, name))

    def of(self, name: str, n: int) -> tuple[float, float]:
        """(A_n in the signal's SI unit, phi_n [rad]) of the signal called ``name`` (name or key, e.g.
        ``"main.fz"``) at order ``n`` (1..N)."""
        n = _positive_int(n, "n", self.cos.shape[0])
        j = self._column(name)
        return float(self.amplitude[n - 1, j]), float(self.phase_rad[n - 1, j])

    def mean_of(self, name: str) -> float:
        """The mean of the signal called ``name`` over the window, in its SI unit."""
        return float(self.mean[self._column(name)])

    def rows(self) -> list[dict]:
        """One dict per signal and order (n = 0 is the mean): ``signal``, ``unit`` (SI), ``n``,
        ``frequency_Hz``, ``amplitude``, ``phase_deg`` (``None`` for the mean), ``cos``, ``sin`` (the field
        names of :data:`rotortrim.signals.HARMONIC_FIELDS`)."""
        out = []
        f1 = self.rotor_frequency_rad_s / (2.0 * math.pi)
        amp, ph = self.amplitude, self.phase_rad
        for j, s in enumerate(self.signals):
            out.append({"signal": s.name, "unit": s.unit, _N: 0, _FREQ: 0.0, _AMP: float(self.mean[j]),
                        _PHASE: None, "cos": float(self.mean[j]), "sin": 0.0})
            for i, n in enumerate(self.orders):
                out.append({"signal": s.name, "unit": s.unit, _N: int(n), _FREQ: float(n * f1),
                            _AMP: float(amp[i, j]), _PHASE: math.degrees(float(ph[i, j])),
                            "cos": float(self.cos[i, j]), "sin": float(self.sin[i, j])})
        return out

    def to_dict(self) -> dict:
        """Plain data for JSON: ``rotor``, ``rotor_frequency_rad_s``, ``frequency_Hz`` (of 1/rev),
        ``revolutions``, ``samples_per_rev``, ``orders``, ``convention`` (the formula, in words), ``units``
        (each signal's SI unit, and the fields') and ``signals``: ``{name: {"mean", "amplitude" [N values],
        "phase_deg", "cos", "sin"}}``, amplitudes and coefficients in the signal's unit."""
        amp, ph = self.amplitude, np.degrees(self.phase_rad)
        return {
            "rotor": self.rotor,
            _OMEGA: float(self.rotor_frequency_rad_s),
            _FREQ: float(self.rotor_frequency_rad_s / (2.0 * math.pi)),
            "revolutions": int(self.revolutions),
            "samples_per_rev": int(self.samples_per_rev),
            "orders": [int(n) for n in self.orders],
            "convention": (f"x = mean + sum_n amplitude_n cos(n psi - phase_n), psi the azimuth of blade 0 of "
                           f"rotor {self.rotor!r} from aft in the sense of rotation"),
            "units": {s.name: s.unit for s in self.signals} | {_OMEGA: "rad/s", _FREQ: "Hz", _PHASE: "deg"},
            "signals": {
                s.name: {"mean": float(self.mean[j]), _AMP: amp[:, j].tolist(), _PHASE: ph[:, j].tolist(), "cos": self.cos[:, j].tolist(),
                         "sin": self.sin[:, j].tolist()}
                for j, s in enumerate(self.signals)
            },
        }

    def to_dataframe(self):
        """The :meth:`rows` as a pandas ``DataFrame`` indexed by (signal, n). Needs pandas."""
        try:
            import pandas as pd
        except ImportError:
            raise ImportError("to_dataframe needs pandas: pip install pandas") from None
        return pd.DataFrame(self.rows()).set_index(["signal", "n"])


def default_signals(output_signals: Sequence[S.Signal], rotor_names: Sequence[str]) -> tuple[S.Signal, ...]:
    """The signals analysed by default: the six body accelerations (udot .. rdot) and every rotor's hub
    force and moment on the body (``ROTOR.fx`` .. ``ROTOR.mz``, body axes), from ``output_signals`` (a
    run's output signals) and the ``rotor_names``."""
    names = [s.name for s in S.ACCELERATIONS]
    names += [f"{r}.{c}" for r in rotor_names for c in ("fx", "fy", "fz", "mx", "my", "mz")]
    return tuple(S.find(output_signals, n) for n in names)


def history_harmonics(
    run: SimulationResult, n: int = 6, signals: Sequence[str] | None = None, revolutions: int | None = None,
    rotor: str = "main", gear_ratio: float = 1.0, phase_rad: float = 0.0, rotor_names: Sequence[str] = (),
) -> Harmonics:
    """Harmonics of the outputs in a recorded run's time history, over its last ``revolutions``.

    Parameters
    ----------
    run : SimulationResult
        A run with ``record=True`` at a constant rotor speed (hold mode; uniform steps, so uniform azimuth).
    n : int, optional
        Highest harmonic order N (default 6), below the Nyquist order of the run's steps per revolution.
    signals : sequence of str, optional
        Output names or keys (``"main.fz"``, ``"udot_m_s2"``); default :func:`default_signals`.
    revolutions : int, optional
        The last this many whole revolutions of the history are analysed (default all whole ones).
    rotor : str, optional
        Name of the reference rotor whose blade 0 azimuth is psi (default ``"main"``).
    gear_ratio, phase_rad : float, optional
        Its gear ratio to the drivetrain (dimensionless) and blade 0's azimuth [rad] at drivetrain azimuth 0:
        psi = gear_ratio * azimuth + phase_rad (defaults 1 and 0; :func:`trim_harmonics` takes them from the
        packed model).
    rotor_names : sequence of str, optional
        The run's rotor names, for the default signals (their hub loads).

    Returns
    -------
    Harmonics
    """
    if run.history is None:
        raise ValueError("run: made with record=False; harmonics need its time history (record=True)")
    n = _positive_int(n, "n")
    nx = len(run.state_signals)
    rows = run.history[:-1]  # the start of every step (the last row is the start of the next window)
    omega = run.history[:, L.X_OMEGA]
    if np.ptp(omega) > 1e-9 * max(abs(omega[0]), 1.0):
        raise ValueError("run: the rotor speed changed during the run; harmonics need a constant speed "
                         "(a hold-mode run)")
    if signals is None:
        sigs = default_signals(run.output_signals, rotor_names)
    else:
        sigs = tuple(S.find(run.output_signals, name) for name in signals)
    gear, phase = float(gear_ratio), float(phase_rad)
    dpsi = gear * omega[0] * run.dt_s
    steps_per_rev = 2.0 * math.pi / dpsi if dpsi > 0 else float("inf")
    spr = int(round(steps_per_rev))
    if not math.isfinite(steps_per_rev) or abs(steps_per_rev - spr) > 1e-6 * spr:
        raise ValueError(f"run: {steps_per_rev:.6g} steps per revolution of the reference rotor; harmonics need "
                         "a whole number")
    whole = rows.shape[0] // spr
    if whole < 1:
        raise ValueError(f"run: {rows.shape[0]} steps, less than one revolution ({spr} steps)")
    revs = whole if revolutions is None else _positive_int(revolutions, "revolutions", whole)
    window = rows[rows.shape[0] - revs * spr:]
    psi0 = gear * window[0, L.X_AZ] + phase
    cols = np.array([nx + s.index for s in sigs], dtype=int)
    mean, a, b = fourier_coefficients(window[:, cols], revs, n, psi0)
    return Harmonics(signals=sigs, mean=mean, cos=a, sin=b, rotor=str(rotor), rotor_frequency_rad_s=float(gear * omega[0]),
                     revolutions=revs, samples_per_rev=spr)


def trim_harmonics(
    result: RotorcraftTrimResult, n: int = 6, revolutions: int = 2, settle_revolutions: int = 4,
    signals: Sequence[str] | None = None,
) -> Harmonics:
    """Harmonics of the hub loads and body accelerations at a trim: its settled state run on in hold mode.

    Parameters
    ----------
    result : RotorcraftTrimResult
        The trim (:func:`rotortrim.trim`); its best iterate is used when it did not converge.
    n : int, optional
        Highest harmonic order N (default 6), below half the trim's steps per revolution.
    revolutions : int, optional
        Whole main-rotor revolutions analysed (default 2), 1..100.
    settle_revolutions : int, optional
        Revolutions run first, not analysed (default 4, 0..100): the flap and inflow transient left at the
        end of the trim's last run decays over them.
    signals : sequence of str, optional
        Output names or keys; default the body accelerations and each rotor's hub force and moment
        (:func:`default_signals`).

    Returns
    -------
    Harmonics
        Referenced to blade 0 of the main (first) rotor.
    """
    if not isinstance(result, RotorcraftTrimResult):
        raise TypeError(f"result = {result!r}: expected the result of rotortrim.trim(), not {type(result).__name__}")
    n = _positive_int(n, "n")
    revolutions = _positive_int(revolutions, "revolutions", MAX_REVOLUTIONS)
    if isinstance(settle_revolutions, bool) or not isinstance(settle_revolutions, numbers.Integral) or not (
        0 <= settle_revolutions <= MAX_REVOLUTIONS
    ):
        raise ValueError(f"settle_revolutions = {settle_revolutions!r}: must be a whole number 0..{MAX_REVOLUTIONS}")
    problem = result.problem
    sim = problem.simulator
    if 2 * n >= sim.steps_per_rev:
        raise ValueError(f"n = {n}: must be below the Nyquist order {sim.steps_per_rev / 2:g} of the trim's "
                         f"{sim.steps_per_rev} steps per revolution (at most {(sim.steps_per_rev - 1) // 2})")
    names = list(sim.packed.rotor_names)
    sigs = None if signals is None else [S.find(sim.output_signals, s).name for s in signals]
    x = result.x
    pitch, roll = problem.attitude(x)
    cond = problem.condition_of(x)
    x0 = sim.initial_state(cond, pitch, roll, internal=result.state)
    total = revolutions + int(settle_revolutions)
    run = sim.run(x0, result.controls_rad, cond, revolutions=total, average_revolutions=revolutions,
                  hold=True, record=True)
    if not run.meta.get("finite", True):
        raise ValueError("the hold-mode run from the trim went non-finite; no harmonics")
    rp = sim.packed.rp
    return history_harmonics(run, n=n, signals=sigs, revolutions=revolutions, rotor=names[0],
                             gear_ratio=float(rp[0, L.R_GEAR]), phase_rad=float(rp[0, L.R_PHASE]), rotor_names=names)
