"""Control-design linear algebra: controllability, servo condition, pole placement, LQR.

These are the tools behind the inner-loop design of docs/inner_loop.md (paper Eqs.
(18)-(19)); the computations run in the C++ core (``cpp/src/place.cpp``, ``lqr.cpp``,
``controllability.cpp``) with the GIL released.

- :func:`controllability_report` / :func:`is_controllable`: orthogonal staircase
  reduction of ``(A, B)`` (Van Dooren 1981) with a tolerance relative to the norms of
  ``A`` and ``B``; the uncontrollable modes are the values where the PBH test fails.
- :func:`servo_condition`: ``rank [[A, B], [C, 0]] == n + p``.
- :func:`place`: robust pole placement (Kautsky, Nichols & Van Dooren 1985, method 0,
  with the Tits & Yang 1996 determinant-maximizing update for complex pairs), the same
  problem :func:`scipy.signal.place_poles` solves.
- :func:`lqr`: continuous-time LQR with python-control's convention, from the ordered
  Schur form of the Hamiltonian (Laub 1979) refined by Newton-Kleinman steps.

Bad input raises :class:`ValueError` naming the argument; a domain failure (an
uncontrollable or unstabilizable pair, no stabilizing Riccati solution) raises
:class:`ControllabilityError`, a subclass of :class:`ValueError`.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _core

__all__ = [
    "ControllabilityError",
    "ControllabilityReport",
    "ServoConditionReport",
    "controllability_report",
    "is_controllable",
    "lqr",
    "place",
    "servo_condition",
    "servo_condition_report",
]

ControllabilityError = _core.ControllabilityError
ControllabilityReport = _core.ControllabilityReport
ServoConditionReport = _core.ServoConditionReport


def _matrix(name: str, value: ArrayLike) -> NDArray[np.float64]:
    """``value`` as a finite 2-D float array, or ValueError naming ``name``."""
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name}: expected a real 2-D array, got {type(value).__name__}") from exc
    if a.ndim != 2:
        raise ValueError(f"{name}: expected a 2-D array, got {a.ndim}-D with shape {a.shape}")
    if a.size == 0:
        raise ValueError(f"{name}: expected a non-empty array, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        i, j = np.argwhere(~np.isfinite(a))[0]
        raise ValueError(f"{name}: entry ({i}, {j}) is not finite ({a[i, j]})")
    return a


def _pair(A: ArrayLike, B: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    a = _matrix("A", A)
    b = _matrix("B", B)
    if a.shape[0] != a.shape[1]:
        raise ValueError(f"A: expected a square matrix, got shape {a.shape}")
    if b.shape[0] != a.shape[0]:
        raise ValueError(f"B: expected {a.shape[0]} rows (A is {a.shape}), got shape {b.shape}")
    return a, b


def controllability_report(A: ArrayLike, B: ArrayLike) -> Any:
    """Controllability of ``(A, B)``: rank, tolerance, verdict and uncontrollable modes.

    Returns a :class:`ControllabilityReport` with attributes ``rank`` (dimension of the
    controllable subspace), ``n``, ``tolerance`` (relative to ``||A||_F`` and ``||B||_F``),
    ``controllable`` and ``uncontrollable_modes`` (complex array, ``n - rank`` values).
    """
    a, b = _pair(A, B)
    return _core.controllability_report(a, b)


def is_controllable(A: ArrayLike, B: ArrayLike) -> bool:
    """Whether ``(A, B)`` is controllable (same verdict as :func:`controllability_report`)."""
    a, b = _pair(A, B)
    return bool(_core.is_controllable(a, b))


def servo_condition_report(A: ArrayLike, B: ArrayLike, C: ArrayLike) -> Any:
    """``rank [[A, B], [C, 0]]`` against the ``n + p`` needed for integral servo action."""
    a, b = _pair(A, B)
    c = _matrix("C", C)
    if c.shape[1] != a.shape[0]:
        raise ValueError(f"C: expected {a.shape[0]} columns (A is {a.shape}), got shape {c.shape}")
    return _core.servo_condition_report(a, b, c)


def servo_condition(A: ArrayLike, B: ArrayLike, C: ArrayLike) -> bool:
    """Whether ``rank [[A, B], [C, 0]] == n + p`` (no transmission zero at the origin)."""
    return bool(servo_condition_report(A, B, C).satisfied)


def place(A: ArrayLike, B: ArrayLike, poles: ArrayLike) -> NDArray[np.float64]:
    """State-feedback gain ``K`` (shape ``(m, n)``) with ``eig(A - B K) == poles``.

    ``poles`` is a sequence of ``n`` real or complex numbers; complex poles must come with
    their conjugates, and a pole may be repeated at most ``rank(B)`` times. Among the
    gains that place the poles, the one whose closed-loop eigenvector matrix has the
    largest ``|det|`` (unit-norm columns) is returned, which keeps the poles insensitive
    to perturbations. Raises :class:`ControllabilityError` if ``(A, B)`` is not
    controllable.
    """
    a, b = _pair(A, B)
    try:
        p = np.asarray(poles, dtype=complex)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"poles: expected a sequence of numbers, got {poles!r}") from exc
    if p.ndim != 1:
        raise ValueError(f"poles: expected a 1-D sequence, got shape {p.shape}")
    if p.size != a.shape[0]:
        raise ValueError(f"poles: expected {a.shape[0]} poles (A is {a.shape}), got {p.size}")
    if not np.all(np.isfinite(p)):
        i = int(np.argwhere(~np.isfinite(p))[0, 0])
        raise ValueError(f"poles: entry {i} is not finite ({p[i]})")
    return np.asarray(_core.place(a, b, p))


def lqr(
    A: ArrayLike, B: ArrayLike, Q: ArrayLike, R: ArrayLike
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.complex128]]:
    """Continuous-time LQR: ``(K, S, E)`` as python-control's ``lqr``.

    ``S`` is the stabilizing solution of ``A'S + SA - S B R^-1 B' S + Q = 0``,
    ``K = R^-1 B' S`` (the control is ``u = -K x``) and ``E = eig(A - B K)``. ``Q`` must be
    symmetric positive semidefinite and ``R`` symmetric positive definite. Raises
    :class:`ControllabilityError` if ``(A, B)`` is not stabilizable or no stabilizing
    solution exists.
    """
    a, b = _pair(A, B)
    q = _matrix("Q", Q)
    r = _matrix("R", R)
    n, m = b.shape
    if q.shape != (n, n):
        raise ValueError(f"Q: expected shape ({n}, {n}) (A is {a.shape}), got {q.shape}")
    if r.shape != (m, m):
        raise ValueError(f"R: expected shape ({m}, {m}) (B has {m} columns), got {r.shape}")
    K, S, E = _core.lqr(a, b, q, r)
    return np.asarray(K), np.asarray(S), np.asarray(E)
