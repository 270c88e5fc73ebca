"""uavform.control against independent references (docs/inner_loop.md, Eqs. (18)-(19)).

References: scipy.signal.place_poles (Tits-Yang), scipy.linalg.solve_continuous_are,
python-control's lqr, and plain numpy rank computations for the PBH test and the
servo condition.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import control
import numpy as np
import pytest
import scipy.linalg
import scipy.signal
import uavform.control as uc

# ---------------------------------------------------------------------------------------
# Random problems
# ---------------------------------------------------------------------------------------


def random_poles(rng: np.random.Generator, n: int, sep: float = 0.3) -> np.ndarray:
    """n left-half-plane poles, pairwise (and from every conjugate) >= sep apart."""
    while True:
        pairs = int(rng.integers(0, n // 2 + 1))
        p: list[complex] = []
        misses = 0
        while len(p) < n and misses < 200:
            pair = len(p) < 2 * pairs
            z = complex(rng.uniform(-6.0, -0.5), rng.uniform(0.5, 3.0) if pair else 0.0)
            if all(abs(q - z) >= sep and abs(q - z.conjugate()) >= sep for q in p):
                p += [z, z.conjugate()] if pair else [z]
            else:
                misses += 1
        if len(p) == n:
            return rng.permutation(np.array(p))


def placement_shape(t: int) -> tuple[int, int]:
    """(n, m) of the t-th random placement problem.

    m cycles through 1..4 and n runs up to 12 for m >= 2. A single input is limited to
    n <= 4: with one input the gain is unique and, for random systems with more states,
    the closed-loop eigenvector matrix has condition numbers of 1e9-1e11, so every method
    (scipy's included) misses the poles by ~1e-4; the C++ suite checks those sizes
    against the conditioning bound instead.
    """
    m = 1 + t % 4
    n = 1 + (t // 4) % 4 if m == 1 else m + (t // 4) % (13 - m)
    return n, m


def match_error(want: np.ndarray, got: np.ndarray) -> float:
    """Largest relative distance from a requested pole to its greedily matched eigenvalue."""
    left = list(got)
    worst = 0.0
    for p in want:
        k = int(np.argmin([abs(g - p) for g in left]))
        worst = max(worst, abs(left.pop(k) - p) / abs(p))
    return worst


def eigvec_cond(F: np.ndarray) -> float:
    """Condition number of the eigenvector matrix of F with unit-norm columns."""
    _, V = np.linalg.eig(F)
    V = V / np.linalg.norm(V, axis=0)
    return float(np.linalg.cond(V))


@dataclass
class Placement:
    A: np.ndarray
    B: np.ndarray
    poles: np.ndarray
    K: np.ndarray
    K_scipy: np.ndarray


@pytest.fixture(scope="module")
def placements() -> list[Placement]:
    rng = np.random.default_rng(20240611)
    out = []
    for t in range(504):
        n, m = placement_shape(t)
        A = rng.standard_normal((n, n))
        B = rng.standard_normal((n, m))
        poles = random_poles(rng, n)
        with warnings.catch_warnings():  # scipy warns when it stops at maxiter
            warnings.simplefilter("ignore", UserWarning)
            K_scipy = scipy.signal.place_poles(A, B, poles).gain_matrix
        out.append(Placement(A, B, poles, uc.place(A, B, poles), K_scipy))
    return out


# ---------------------------------------------------------------------------------------
# Pole placement
# ---------------------------------------------------------------------------------------


def test_place_assigns_the_requested_poles(placements: list[Placement]) -> None:
    assert len(placements) >= 500
    assert sum(np.any(np.iscomplex(c.poles)) for c in placements) > 250
    errors = []
    for c in placements:
        n, m = c.B.shape
        assert c.K.shape == (m, n)
        assert c.K.dtype == np.float64
        errors.append(match_error(c.poles, np.linalg.eigvals(c.A - c.B @ c.K)))
    assert max(errors) < 1e-6


def test_place_is_as_robust_as_scipy(placements: list[Placement]) -> None:
    # The eigenvector conditioning is what robust placement optimizes; compare it with
    # scipy's Tits-Yang result on the same problems (median of the per-problem ratio).
    ratios = [eigvec_cond(c.A - c.B @ c.K) / eigvec_cond(c.A - c.B @ c.K_scipy) for c in placements]
    assert np.median(ratios) <= 2.0
    # With a single input there is no eigenvector freedom: both gains are the same.
    single = [r for r, c in zip(ratios, placements, strict=True) if c.B.shape[1] == 1]
    np.testing.assert_allclose(single, 1.0, rtol=1e-6)


def test_place_single_input_matches_the_textbook_gain() -> None:
    # x'' = u with poles -1 +- 2j: s^2 + 2 s + 5, K = [5, 2].
    K = uc.place([[0.0, 1.0], [0.0, 0.0]], [[0.0], [1.0]], [-1 + 2j, -1 - 2j])
    np.testing.assert_allclose(K, [[5.0, 2.0]], rtol=1e-13)


def test_place_accepts_lists_and_repeated_poles_up_to_rank_b() -> None:
    rng = np.random.default_rng(3)
    A = rng.standard_normal((6, 6))
    B = rng.standard_normal((6, 2))
    poles = [-1.0, -1.0, -2 + 1j, -2 - 1j, -2 + 1j, -2 - 1j]
    K = uc.place(A.tolist(), B.tolist(), poles)
    assert match_error(np.array(poles), np.linalg.eigvals(A - B @ K)) < 1e-8


def test_place_reduces_a_rank_deficient_b() -> None:
    rng = np.random.default_rng(4)
    A = rng.standard_normal((5, 5))
    b = rng.standard_normal((5, 2))
    B = np.hstack([b, b[:, :1] + b[:, 1:]])  # rank 2, three columns
    poles = np.array([-1.0, -1.0, -2.0, -3.0, -4.0])
    K = uc.place(A, B, poles)
    assert K.shape == (3, 5)
    assert match_error(poles, np.linalg.eigvals(A - B @ K)) < 1e-8
    with pytest.raises(ValueError, match=r"poles: -1 is repeated 3 times but rank\(B\) = 2"):
        uc.place(A, B, [-1.0, -1.0, -1.0, -2.0, -3.0])


# ---------------------------------------------------------------------------------------
# LQR
# ---------------------------------------------------------------------------------------


def lqr_shape(t: int) -> tuple[int, int]:
    """(n, m) of the t-th random LQR problem; a single input only up to n = 6.

    Single-input systems with more states are so weakly controllable that ||S|| reaches
    1e8 and the Riccati equation's condition number with it: ours and scipy's solutions
    then both have residuals at rounding level yet differ by ~1e-8 (checked separately
    by test_lqr_residual_is_at_rounding_level).
    """
    m = 1 + t % 4
    n = 1 + (t // 4) % 6 if m == 1 else m + (t // 4) % (13 - m)
    return n, m


def random_lqr(rng: np.random.Generator, n: int, m: int) -> tuple[np.ndarray, ...]:
    A = rng.standard_normal((n, n))
    B = rng.standard_normal((n, m))
    C = rng.standard_normal((int(rng.integers(1, n + 1)), n))
    M = rng.standard_normal((m, m))
    return A, B, C.T @ C, M @ M.T + 0.1 * np.eye(m)


def relative_residual(A, B, Q, R, S) -> float:  # type: ignore[no-untyped-def]
    G = B @ np.linalg.solve(R, B.T)
    res = A.T @ S + S @ A - S @ G @ S + Q
    ns = np.linalg.norm(S)
    scale = np.linalg.norm(Q) + 2 * np.linalg.norm(A) * ns + np.linalg.norm(G) * ns**2
    return float(np.linalg.norm(res) / scale)


def test_lqr_matches_scipy_care() -> None:
    rng = np.random.default_rng(77)
    worst_S = worst_K = 0.0
    hidden = 0
    for t in range(220):
        n, m = lqr_shape(t)
        A, B, Q, R = random_lqr(rng, n, m)
        if t % 5 == 0 and n >= 2:
            # Stabilizable, not controllable: a stable mode B cannot reach.
            T = np.linalg.qr(rng.standard_normal((n, n)))[0]
            At = rng.standard_normal((n, n))
            At[-1, :-1] = 0.0
            At[-1, -1] = -0.5 - t % 3
            Bt = rng.standard_normal((n, m))
            Bt[-1] = 0.0
            A, B = T @ At @ T.T, T @ Bt
            assert not uc.is_controllable(A, B)
            hidden += 1
        K, S, E = uc.lqr(A, B, Q, R)
        S_ref = scipy.linalg.solve_continuous_are(A, B, Q, R)
        K_ref = np.linalg.solve(R, B.T @ S_ref)
        worst_S = max(worst_S, np.linalg.norm(S - S_ref) / np.linalg.norm(S_ref))
        worst_K = max(worst_K, np.linalg.norm(K - K_ref) / np.linalg.norm(K_ref))
        np.testing.assert_allclose(S, S.T, rtol=0, atol=1e-14 * np.linalg.norm(S))
        assert np.linalg.eigvalsh(S).min() > -1e-12 * np.linalg.norm(S)
        assert np.all(np.linalg.eigvals(A - B @ K).real < 0)
        assert match_error(np.sort_complex(E), np.linalg.eigvals(A - B @ K)) < 1e-9
    assert hidden >= 40
    assert worst_S < 1e-8
    assert worst_K < 1e-8


def test_lqr_residual_is_at_rounding_level() -> None:
    rng = np.random.default_rng(78)
    for n in range(1, 13):
        for _ in range(3):
            A, B, Q, R = random_lqr(rng, n, 1)
            _, S, _ = uc.lqr(A, B, Q, R)
            S_ref = scipy.linalg.solve_continuous_are(A, B, Q, R)
            ours = relative_residual(A, B, Q, R, S)
            assert ours < max(10 * relative_residual(A, B, Q, R, S_ref), 1e-15)


def test_lqr_uses_python_control_conventions() -> None:
    rng = np.random.default_rng(79)
    A, B, Q, R = random_lqr(rng, 5, 2)
    K, S, E = uc.lqr(A, B, Q, R)
    K_ref, S_ref, E_ref = control.lqr(A, B, Q, R)
    np.testing.assert_allclose(K, K_ref, rtol=1e-9)
    np.testing.assert_allclose(S, S_ref, rtol=1e-9)
    np.testing.assert_allclose(np.sort_complex(E), np.sort_complex(E_ref), rtol=1e-9)


def test_lqr_double_integrator_closed_form() -> None:
    K, S, _ = uc.lqr([[0.0, 1.0], [0.0, 0.0]], [[0.0], [1.0]], np.eye(2), [[1.0]])
    r3 = np.sqrt(3.0)
    np.testing.assert_allclose(S, [[r3, 1.0], [1.0, r3]], rtol=1e-14)
    np.testing.assert_allclose(K, [[1.0, r3]], rtol=1e-14)


# ---------------------------------------------------------------------------------------
# Controllability and the servo condition
# ---------------------------------------------------------------------------------------


def pbh_deficient(A: np.ndarray, B: np.ndarray, lam: complex) -> bool:
    n = A.shape[0]
    return bool(np.linalg.matrix_rank(np.hstack([A - lam * np.eye(n), B]), tol=1e-8) < n)


def test_controllability_report_agrees_with_pbh_and_ctrb() -> None:
    rng = np.random.default_rng(5)
    for t in range(40):
        n = 3 + t % 4
        m = 1 + t % 2
        A = rng.standard_normal((n, n))
        B = rng.standard_normal((n, m))
        if t % 2:
            # Hide the mode -2 (and for t % 4 == 3 also 0.5) behind an orthogonal change of basis.
            hid = [-2.0] if t % 4 == 1 else [-2.0, 0.5]
            k = len(hid)
            At = rng.standard_normal((n, n))
            At[n - k :, : n - k] = 0.0
            At[n - k :, n - k :] = np.diag(hid)
            Bt = rng.standard_normal((n, m))
            Bt[n - k :] = 0.0
            T = np.linalg.qr(rng.standard_normal((n, n)))[0]
            A, B = T @ At @ T.T, T @ Bt
        rep = uc.controllability_report(A, B)
        ctrb_rank = np.linalg.matrix_rank(control.ctrb(A, B), tol=1e-9)
        assert rep.n == n
        assert rep.rank == ctrb_rank
        assert rep.controllable == (ctrb_rank == n) == uc.is_controllable(A, B)
        assert 0 < rep.tolerance < 1e-12
        modes = np.asarray(rep.uncontrollable_modes)
        assert modes.dtype == np.complex128 and modes.shape == (n - rep.rank,)
        # The reported modes are exactly the eigenvalues of A that fail the PBH test.
        failing = np.array([lam for lam in np.linalg.eigvals(A) if pbh_deficient(A, B, lam)])
        assert len(failing) == len(modes)
        if len(failing):
            assert match_error(failing, modes) < 1e-8


def test_servo_condition_against_numpy_rank() -> None:
    rng = np.random.default_rng(6)
    for t in range(30):
        n, m = 2 + t % 6, 1 + t % 3
        p = 1 + t % min(m, n)
        A = rng.standard_normal((n, n))
        B = rng.standard_normal((n, m))
        C = rng.standard_normal((p, n))
        if t % 2:
            # A transmission zero at the origin: C A^-1 B loses rank.
            w = np.linalg.solve(A, B[:, 0])
            C = C - np.outer(C @ w, w) / (w @ w)
        M = np.block([[A, B], [C, np.zeros((p, m))]])
        expected = np.linalg.matrix_rank(M, tol=1e-9) == n + p
        assert uc.servo_condition(A, B, C) == expected
        assert expected == (t % 2 == 0)
        rep = uc.servo_condition_report(A, B, C)
        assert rep.required == n + p and rep.satisfied == expected


# ---------------------------------------------------------------------------------------
# Errors: every bad input names its argument
# ---------------------------------------------------------------------------------------

A3 = np.diag([1.0, 2.0, 3.0]) + np.diag([1.0, 1.0], 1)
B3 = np.array([[0.0, 1.0], [0.0, 1.0], [1.0, 0.0]])
P3 = np.array([-1.0, -2.0, -3.0])


def _with(a: np.ndarray, idx: tuple[int, ...], value: float) -> np.ndarray:
    a = np.array(a, dtype=float)
    a[idx] = value
    return a


@pytest.mark.parametrize(
    ("args", "match"),
    [
        ((np.ones((3, 2)), B3, P3), "A: expected a square matrix"),
        ((A3, np.ones((2, 2)), P3), "B: expected 3 rows"),
        ((A3, np.ones(3), P3), "B: expected a 2-D array"),
        ((A3, B3, P3[:2]), "poles: expected 3 poles"),
        ((A3, B3, np.ones((3, 1))), "poles: expected a 1-D sequence"),
        ((_with(A3, (1, 2), np.nan), B3, P3), r"A: entry \(1, 2\) is not finite"),
        ((A3, _with(B3, (0, 1), np.inf), P3), r"B: entry \(0, 1\) is not finite"),
        ((A3, B3, [-1.0, np.nan, -3.0]), "poles: entry 1 is not finite"),
        ((A3, B3, [-1 + 2j, -1 - 2.5j, -3.0]), r"poles: \(-1\+2j\) has no complex conjugate"),
        ((A3, B3, [-1 + 2j, -2.0, -3.0]), r"poles: \(-1\+2j\) has no complex conjugate"),
        ((A3, B3, [2.0, 2.0, 2.0]), r"poles: 2 is repeated 3 times but rank\(B\) = 2"),
        ((A3, np.zeros((3, 2)), P3), "B: "),
    ],
)
def test_place_rejects_bad_input(args: tuple, match: str) -> None:
    with pytest.raises(ValueError, match=match) as info:
        uc.place(*args)
    assert not isinstance(info.value, uc.ControllabilityError)


def test_core_messages_name_the_argument_too() -> None:
    # The C++ layer validates on its own (it is usable without the Python wrapper).
    with pytest.raises(ValueError, match="poles: expected 3 poles"):
        uc._core.place(A3, B3, P3[:2])
    with pytest.raises(ValueError, match="A: expected a non-empty square matrix, got 3x2"):
        uc._core.lqr(np.ones((3, 2)), B3, np.eye(3), np.eye(2))


def test_place_uncontrollable_pair_raises_controllability_error() -> None:
    A = np.diag([1.0, -7.0, 2.0])
    B = np.array([[1.0], [0.0], [1.0]])
    with pytest.raises(uc.ControllabilityError, match=r"not controllable.*-7") as info:
        uc.place(A, B, P3)
    assert isinstance(info.value, ValueError)
    rep = uc.controllability_report(A, B)
    assert rep.rank == 2 and not rep.controllable
    np.testing.assert_allclose(rep.uncontrollable_modes, [-7.0], atol=1e-12)


Q3 = np.eye(3)
R2 = np.eye(2)


@pytest.mark.parametrize(
    ("args", "match"),
    [
        ((A3, B3, np.eye(2), R2), r"Q: expected shape \(3, 3\)"),
        ((A3, B3, Q3, np.eye(3)), r"R: expected shape \(2, 2\)"),
        ((np.ones((2, 3)), B3, Q3, R2), "A: expected a square matrix"),
        ((A3, B3[:2], Q3, R2), "B: expected 3 rows"),
        ((A3, B3, _with(Q3, (2, 2), np.nan), R2), r"Q: entry \(2, 2\) is not finite"),
        ((A3, B3, Q3, _with(R2, (0, 0), np.inf)), r"R: entry \(0, 0\) is not finite"),
        ((A3, B3, _with(Q3, (0, 1), 0.5), R2), "Q: expected a symmetric matrix"),
        ((A3, B3, _with(Q3, (1, 1), -0.1), R2), "Q: expected a positive semidefinite matrix"),
        ((A3, B3, Q3, np.ones((2, 2))), "R: expected a positive definite matrix"),
        ((A3, B3, Q3, -R2), "R: expected a positive definite matrix"),
        ((A3, B3, Q3, _with(R2, (0, 1), 0.3)), "R: expected a symmetric matrix"),
    ],
)
def test_lqr_rejects_bad_input(args: tuple, match: str) -> None:
    with pytest.raises(ValueError, match=match) as info:
        uc.lqr(*args)
    assert not isinstance(info.value, uc.ControllabilityError)


def test_lqr_domain_failures_raise_controllability_error() -> None:
    # An unstable mode (0.7) that B cannot reach.
    A = np.diag([0.7, -1.0, 2.0])
    B = np.array([[0.0], [1.0], [1.0]])
    with pytest.raises(uc.ControllabilityError, match=r"not stabilizable.*0\.7"):
        uc.lqr(A, B, Q3, np.eye(1))
    # The same mode stable is fine.
    uc.lqr(np.diag([-0.7, -1.0, 2.0]), B, Q3, np.eye(1))
    # An undamped oscillator that Q does not see has no stabilizing solution.
    with pytest.raises(uc.ControllabilityError, match="imaginary axis"):
        uc.lqr([[0.0, 1.0], [-1.0, 0.0]], [[0.0], [1.0]], np.zeros((2, 2)), [[1.0]])


@pytest.mark.parametrize(
    ("fn", "args", "match"),
    [
        (uc.controllability_report, (np.ones((2, 3)), np.ones((2, 1))), "A: "),
        (uc.is_controllable, (np.eye(3), np.ones((2, 1))), "B: expected 3 rows"),
        (uc.is_controllable, (np.eye(2), [[np.nan], [1.0]]), r"B: entry \(0, 0\)"),
        (
            uc.servo_condition,
            (np.eye(3), np.ones((3, 1)), np.ones((1, 2))),
            "C: expected 3 columns",
        ),
        (uc.servo_condition, (np.eye(3), np.ones((3, 1)), "abc"), "C: "),
    ],
)
def test_checks_reject_bad_input(fn, args, match) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(ValueError, match=match):
        fn(*args)
