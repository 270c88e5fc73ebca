"""python-control interop: ``LinearModel.to_control()`` and the formation's closed loop
``formation_model(...).to_control()`` are checked with python-control's own
``step_response`` against independent references (the matrix exponential of the
augmented system, scipy.signal.lsim)."""

from __future__ import annotations

import numpy as np
import pytest
import uavform
from scipy.linalg import expm
from scipy.signal import lsim
from uavform.stability import FormationModel, formation_model

ct = pytest.importorskip("control")


@pytest.fixture(scope="module")
def lin() -> uavform.LinearModel:
    af = uavform.Airframe.paper_uav()
    return uavform.linearize(af, uavform.trim(af, 38.0, 500.0))


def _step_expm(A: np.ndarray, B: np.ndarray, C: np.ndarray, t: np.ndarray, j: int) -> np.ndarray:
    """y(t) on the uniform grid ``t`` for a unit step on input j from x(0) = 0:
    exp([[A, b], [0, 0]] dt) advances (x, 1) exactly by one step, also for a singular A."""
    nx = A.shape[0]
    M = np.zeros((nx + 1, nx + 1))
    M[:nx, :nx] = A
    M[:nx, nx] = B[:, j]
    Phi = expm(M * (t[1] - t[0]))
    z = np.zeros(nx + 1)
    z[nx] = 1.0
    out = []
    for _ in t:
        out.append(C @ z[:nx])
        z = Phi @ z
    return np.array(out)


@pytest.mark.parametrize("channel", ["lon", "lat"])
def test_linear_model_step_response_matches_matrix_exponential(
    lin: uavform.LinearModel, channel: str
) -> None:
    sys = lin.to_control(channel)
    A, B, C = (getattr(lin, f"{m}_{channel}") for m in "ABC")
    np.testing.assert_array_equal(sys.A, A)
    np.testing.assert_array_equal(sys.B, B)
    np.testing.assert_array_equal(sys.C, C)
    assert not np.any(sys.D)
    t = np.linspace(0.0, 10.0, 201)
    resp = ct.step_response(sys, T=t)
    y = np.asarray(resp.outputs)  # (outputs, inputs, time)
    for j in range(B.shape[1]):
        ref = _step_expm(A, B, C, t, j)  # (time, outputs)
        scale = max(1.0, float(np.abs(ref).max()))
        np.testing.assert_allclose(y[:, j, :].T, ref, rtol=0, atol=1e-8 * scale)


def test_linear_model_both_channels_is_the_block_diagonal_system(
    lin: uavform.LinearModel,
) -> None:
    sys = lin.to_control()
    np.testing.assert_array_equal(sys.A, lin.A_bar)
    np.testing.assert_array_equal(sys.B, lin.B_bar)
    np.testing.assert_array_equal(sys.C, lin.C_bar)
    assert sys.input_labels == ["throttle_cmd", "elevator_cmd", "aileron_cmd", "rudder_cmd"]
    assert sys.output_labels == ["V", "theta", "psi"]
    assert sys.state_labels[:6] == list(lin.state_names_lon)
    # No coupling: the lateral outputs do not see the longitudinal inputs.
    dc = np.asarray(ct.step_response(sys, T=np.linspace(0, 5, 51)).outputs)
    assert np.all(dc[2, :2, :] == 0.0) and np.all(dc[:2, 2:, :] == 0.0)
    with pytest.raises(ValueError, match="channel"):
        lin.to_control("roll")


@pytest.fixture(scope="module")
def formation() -> FormationModel:
    return formation_model(uavform.Scenario.paper())


def test_formation_model_is_the_analysed_loop(formation: FormationModel) -> None:
    sc = uavform.Scenario.paper()
    np.testing.assert_array_equal(formation.A, uavform.stability.formation_matrix(sc))
    assert formation.B.shape == (5 * 22, 15) and formation.C.shape == (15, 5 * 22)
    # Its poles are the stability analysis' eigenvalues (direct method).
    rep = uavform.analyze_stability(sc, "direct")
    poles = formation.to_control().poles()
    for lam in rep.eigenvalues:
        assert np.min(np.abs(poles - lam)) < 1e-6 * max(1.0, abs(lam))


def test_formation_step_response_matches_lsim_and_expm(formation: FormationModel) -> None:
    sys = formation.to_control()
    assert sys.input_labels[:3] == ["U1_a_x", "U1_a_y", "U1_a_z"]
    assert sys.output_labels[-1] == "U5_rho_z"
    t = np.linspace(0.0, 8.0, 161)
    j = 0  # a unit acceleration command on U1, north
    y = np.asarray(ct.step_response(sys, T=t, input=j).outputs)[:, 0, :].T  # (time, out)
    u = np.zeros((t.size, formation.B.shape[1]))
    u[:, j] = 1.0
    _, y_lsim, _ = lsim((formation.A, formation.B, formation.C, formation.D), u, t)
    ref = _step_expm(formation.A, formation.B, formation.C, t, j)
    scale = float(np.abs(ref).max())
    assert scale > 1.0  # the formation moved
    np.testing.assert_allclose(y, ref, rtol=0, atol=1e-7 * scale)
    np.testing.assert_allclose(y_lsim, ref, rtol=0, atol=1e-6 * scale)
    # The consensus law drags the others along: every UAV moves north.
    assert np.all(y[-1, 0::3] > 0.0)


def test_formation_model_rejects_bad_input() -> None:
    sc = uavform.Scenario.paper()
    with pytest.raises(ValueError, match="course"):
        formation_model(sc, course=float("nan"))
    sc.plant = "nonlinear"
    with pytest.raises(ValueError, match="plant"):
        formation_model(sc)
    with pytest.raises(TypeError, match="scenario"):
        formation_model("paper")  # type: ignore[arg-type]
