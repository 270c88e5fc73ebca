"""Pole placement fixes eigenvalues, not eigenvectors: the study of docs/eigenstructure.md.

Run: `PYTHONPATH=python .venv/bin/python examples/eigenstructure.py` (about 2 s).
The paper scenario's inner loop is placed three ways on the same augmented pairs (Eq. 17)
and the same requested poles: uavform's own robust placement, scipy's
`place_poles(method="YT")` run to convergence, and the same stopped after one sweep
(`maxiter=1`); scipy's `"KNV0"` refuses complex poles, which both channels request. The
scipy gains are flown as explicit `servo.K_lon`/`servo.K_lat`. The script prints the tables
of docs/eigenstructure.md: the inner loops' eigenstructure, the formation's stability for
each design, and the first-order sensitivities of the placed poles to the coupling.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from typing import Any

import numpy as np
import scipy.linalg
from numpy.typing import NDArray
from scipy.optimize import linear_sum_assignment
from scipy.signal import place_poles
from uavform import Scenario, analyze_stability, critical_gamma
from uavform.scenario import ServoSpec
from uavform.servo import DEFAULT_POLES_LAT, DEFAULT_POLES_LON, augmented_pairs
from uavform.spec import inner_loop
from uavform.stability import closed_loop_model, laplacian_eigenvalues

Array = NDArray[Any]
POLES = {"lon": DEFAULT_POLES_LON, "lat": DEFAULT_POLES_LAT}
SCALES = (1.0, 2.0, 5.0, 10.0)

#: The per-UAV closed loop (docs/stability.md, §1) at course 0 splits exactly into a
#: longitudinal part (north and up axes: V and γ) and a lateral part (east axis: χ).
LON_STATES = ("dV", "dalpha", "dtheta", "q", "dthrottle", "delevator", "z_V", "z_theta",
              "dV_ref", "dgamma_ref", "drho_x", "drho_z")  # fmt: skip
LAT_STATES = ("beta", "phi", "dpsi", "p", "r", "daileron", "drudder", "z_psi", "dchi_ref",
              "drho_y")  # fmt: skip


# --------------------------------------------------------------------------- the designs
def augmented(sc: Scenario) -> dict[str, tuple[Array, Array]]:
    """The augmented pairs (A_aug, B_aug) of Eq. (17) the scenario's servo is designed on."""
    a_lon, b_lon, a_lat, b_lat = augmented_pairs(inner_loop(sc).linear_model)
    return {"lon": (a_lon, b_lon), "lat": (a_lat, b_lat)}


def scipy_gains(sc: Scenario, method: str, maxiter: int) -> dict[str, Array]:
    """scipy's placement of the scenario's requested poles on its augmented pairs, iterated
    to a relative change of |det X| below 1e-8 (scipy's default, 1e-3, stops earlier and
    moves the margins below by a few 1e-6) or for ``maxiter`` sweeps."""
    out = {}
    with warnings.catch_warnings():  # maxiter=1 stops before the tolerance, on purpose
        warnings.simplefilter("ignore", UserWarning)
        for ch, (a, b) in augmented(sc).items():
            r = place_poles(a, b, POLES[ch], method=method, rtol=1e-8, maxiter=maxiter)
            out[ch] = r.gain_matrix
    return out


def designs(sc: Scenario) -> tuple[dict[str, dict[str, Array]], str]:
    """The gains of every design (name → channel → K) and scipy's KNV0 refusal."""
    g = inner_loop(sc).gains
    out = {
        "uavform": {"lon": g.K_lon, "lat": g.K_lat},
        "scipy YT": scipy_gains(sc, "YT", 100),
        "scipy YT, 1 sweep": scipy_gains(sc, "YT", 1),
    }
    try:
        scipy_gains(sc, "KNV0", 100)
        knv0 = "accepted"
    except ValueError as exc:
        knv0 = str(exc)
    return out, knv0


def flown_with(sc: Scenario, gains: dict[str, Array], scale: float = 1.0) -> Scenario:
    """The scenario flying explicit gains, its topology's weights multiplied by ``scale``."""
    s = sc.copy()
    s.servo = ServoSpec(K_lon=gains["lon"], K_lat=gains["lat"])
    if scale != 1.0:
        s.topology = sc.topology.scaled(scale)
    return s


# --------------------------------------------------------------------------- eigenstructure
def matched(a: Array, b: Array) -> tuple[Array, Array]:
    """Indices pairing the eigenvalues a with b (closest overall)."""
    rows, cols = linear_sum_assignment(np.abs(a[:, None] - b[None, :]))
    return rows, cols


def unit_eig(a: Array) -> tuple[Array, Array]:
    """Eigenvalues and unit-norm right eigenvectors, sorted by value."""
    s, v = np.linalg.eig(a)
    order = np.lexsort((s.imag, s.real))
    s, v = s[order], v[:, order]
    return s, v / np.linalg.norm(v, axis=0)


def pole_error(achieved: Array, requested: Array) -> float:
    """Largest relative distance of the achieved poles from the requested ones."""
    r, c = matched(np.asarray(requested), np.asarray(achieved))
    return float(np.max(np.abs(achieved[c] - requested[r]) / np.abs(requested[r])))


def eigenvector_angles(v_ref: Array, s_ref: Array, v: Array, s: Array) -> Array:
    """Angle [deg] between the eigenvectors of corresponding eigenvalues (phase-free)."""
    r, c = matched(s_ref, s)
    cos = np.abs(np.sum(v_ref[:, r].conj() * v[:, c], axis=0))
    return np.degrees(np.arccos(np.clip(cos, 0.0, 1.0)))


def inner_loop_rows(sc: Scenario, des: dict[str, dict[str, Array]]) -> list[dict[str, Any]]:
    """Per design and channel: pole error (of the gains as flown), cond(X), |det X|, ‖K‖,
    the largest eigenvector angle against uavform's design."""
    pairs = augmented(sc)
    ref = {ch: unit_eig(a - b @ des["uavform"][ch]) for ch, (a, b) in pairs.items()}
    rows = []
    for name, gains in des.items():
        flown = inner_loop(flown_with(sc, gains)).gains  # the poles C++ computes for given K
        achieved = {"lon": flown.poles_lon, "lat": flown.poles_lat}
        for ch, (a, b) in pairs.items():
            s, v = unit_eig(a - b @ gains[ch])
            rows.append({
                "design": name, "channel": ch,
                "pole_error": pole_error(achieved[ch], POLES[ch]),
                "cond": float(np.linalg.cond(v)),
                "det": float(abs(np.linalg.det(v))),
                "gain_norm": float(np.linalg.norm(gains[ch])),
                "max_angle": float(np.max(eigenvector_angles(ref[ch][1], ref[ch][0], v, s))),
            })  # fmt: skip
    return rows


# --------------------------------------------------------------------------- the formation
def channel_blocks(sc: Scenario) -> dict[str, tuple[Array, Array]]:
    """(A_c, M_c) of each channel of the per-UAV closed loop (docs/stability.md, §1–2),
    after checking that the two channels do not couple (at course 0 they do not)."""
    m = closed_loop_model(sc)
    a, mm = m.A, m.M(sc.guidance.gamma)
    idx = {ch: [m.state_names.index(n) for n in names]
           for ch, names in (("lon", LON_STATES), ("lat", LAT_STATES))}  # fmt: skip
    assert sorted(idx["lon"] + idx["lat"]) == list(range(a.shape[0]))
    for x in (a, mm):
        assert not np.any(x[np.ix_(idx["lon"], idx["lat"])])
        assert not np.any(x[np.ix_(idx["lat"], idx["lon"])])
    return {ch: (a[np.ix_(i, i)], mm[np.ix_(i, i)]) for ch, i in idx.items()}


def block_margin(a: Array, m: Array, lam: complex) -> float:
    """Largest real part of spec(A − λ M), one Laplacian eigenvalue's block."""
    return float(np.max(np.linalg.eigvals(a - lam * m).real))


def channel_margins(sc: Scenario) -> dict[str, float]:
    """Each channel's share of the margin: the largest real part over the blocks of the
    non-zero Laplacian eigenvalues (the λ = 0 block holds the rigid motion and the placed
    poles)."""
    lam = [x for x in laplacian_eigenvalues(sc.topology) if abs(x) > 0]
    return {
        ch: max(block_margin(a, m, x) for x in lam) for ch, (a, m) in channel_blocks(sc).items()
    }


def last_true(f: Callable[[float], bool], lo: float, hi: float, n: int = 60) -> float | None:
    """The end of the first run of ``f`` true from ``lo``, scanned on ``n`` points of
    [lo, hi] and bisected to 1e-6 relative; None if ``f`` holds up to ``hi``."""
    xs = np.linspace(lo, hi, n)
    prev = xs[0]
    for x in xs[1:]:
        if not f(float(x)):
            a, b = float(prev), float(x)
            while b - a > 1e-6 * b:
                mid = 0.5 * (a + b)
                a, b = (mid, b) if f(mid) else (a, mid)
            return a
        prev = x
    return None


def largest_stable_scale(sc: Scenario, gains: dict[str, Array], sampled: bool) -> float | None:
    """The largest factor on the topology's weights up to which the formation is stable."""
    return last_true(
        lambda k: analyze_stability(flown_with(sc, gains, k), sampled=sampled).stable, 1.0, 20.0
    )


def gamma_window(sc: Scenario, gains: dict[str, Array], sampled: bool) -> tuple[Any, Any]:
    """The stable window of γ: (critical γ, the largest stable γ above the paper's)."""
    s = flown_with(sc, gains)
    low = critical_gamma(s, 0.0, 100.0, sampled=sampled)
    high = last_true(
        lambda g: analyze_stability(s, gamma=g, sampled=sampled).stable, sc.guidance.gamma, 60.0
    )
    return low, high


def formation_rows(sc: Scenario, des: dict[str, dict[str, Array]]) -> list[dict[str, Any]]:
    rows = []
    for name, gains in des.items():
        row: dict[str, Any] = {"design": name}
        for k in SCALES:
            s = flown_with(sc, gains, k)
            row[f"margin x{k:g}"] = analyze_stability(s).max_real_part
            row[f"sampled x{k:g}"] = analyze_stability(s, sampled=True).max_real_part
            row[f"channels x{k:g}"] = channel_margins(s)
        row["scale"] = largest_stable_scale(sc, gains, False)
        row["scale sampled"] = largest_stable_scale(sc, gains, True)
        row["gamma"] = gamma_window(sc, gains, False)
        row["gamma sampled"] = gamma_window(sc, gains, True)
        rows.append(row)
    return rows


def tracking_transfer(sc: Scenario, gains: dict[str, Array], omega: float) -> Array:
    """T(jω): the inner loop's transfer from the references (V, γ, χ) to the flown
    (V, γ, χ), read off the per-UAV loop as T(s) = s H C_v (sI − A)⁻¹ B_a G (the
    references integrate H a, and Δv = G (ΔV, Δγ, Δχ); docs/stability.md, §1)."""
    m = closed_loop_model(flown_with(sc, gains))
    s = 1j * omega
    resolvent = np.linalg.solve(s * np.eye(m.A.shape[0]) - m.A, m.B_a)
    return np.asarray(s * m.H @ m.C_v @ resolvent @ m.G)


# --------------------------------------------------------------------------- first order
def sensitivities(a: Array, m: Array) -> list[dict[str, Any]]:
    """First-order motion of the non-zero eigenvalues s of A under A − λ M:
    ds/dλ = −wᴴ M v / wᴴ v (w, v left and right eigenvectors), with the eigenvalue
    condition number κ = ‖w‖ ‖v‖ / |wᴴ v| and the first-order crossing λ̂ = −Re s / Re ds/dλ
    where the eigenvalue moves right (docs/eigenstructure.md)."""
    s, wl, vr = scipy.linalg.eig(a, left=True, right=True)
    out = []
    for k in np.argsort(s.real)[::-1]:
        if abs(s[k]) < 1e-6 or s[k].imag < 0:  # rigid motion; one of each pair
            continue
        w, v = wl[:, k], vr[:, k]
        wv = w.conj() @ v
        ds = complex(-(w.conj() @ m @ v) / wv)
        kappa = float(np.linalg.norm(w) * np.linalg.norm(v) / abs(wv))
        cross = -s[k].real / ds.real if ds.real > 0 else np.inf
        out.append({"pole": complex(s[k]), "ds": ds, "kappa": kappa, "cross": float(cross)})
    return out


def first_crossing(a: Array, m: Array, hi: float = 1.0) -> float | None:
    """The smallest λ > 0 at which spec(A − λ M) reaches the imaginary axis (measured)."""
    return last_true(lambda x: block_margin(a, m, x) < 0, 1e-4, hi, 200)


def sensitivity_rows(sc: Scenario, des: dict[str, dict[str, Array]]) -> list[dict[str, Any]]:
    rows = []
    for name, gains in des.items():
        for ch, (a, m) in channel_blocks(flown_with(sc, gains)).items():
            sens = sensitivities(a, m)
            predicted = min(r["cross"] for r in sens)
            rows.append({"design": name, "channel": ch, "modes": sens,
                         "predicted": predicted, "measured": first_crossing(a, m)})  # fmt: skip
    return rows


# --------------------------------------------------------------------------- printing
def fmt(x: Any, spec: str = ".4f") -> str:
    if x is None:
        return "none"
    if isinstance(x, complex):
        if abs(x.imag) <= 1e-9 * abs(x):
            return f"{x.real:{spec}}"
        return f"{x.real:{spec}}{x.imag:+{spec}}j"
    return f"{x:{spec}}"


def table(header: list[str], rows: list[list[str]]) -> None:
    """Print a Markdown table."""
    print("| " + " | ".join(header) + " |")
    print("|" + "---|" * len(header))
    for r in rows:
        print("| " + " | ".join(r) + " |")
    print()


def check_augmentation(sc: Scenario) -> None:
    """The exposed augmented pairs are [[A, 0], [C, 0]], [[B], [0]] of the linear model
    (Eq. 17), the pairs the scenario's servo is designed on."""
    lin = inner_loop(sc).linear_model
    for ch, (a, b) in augmented(sc).items():
        a0, b0, c0 = (getattr(lin, f"{x}_{ch}") for x in "ABC")
        n, p = a0.shape[0], c0.shape[0]
        assert np.array_equal(a, np.block([[a0, np.zeros((n, p))], [c0, np.zeros((p, p))]]))
        assert np.array_equal(b, np.vstack([b0, np.zeros((p, b0.shape[1]))]))


def print_inner_loops(sc: Scenario, des: dict[str, dict[str, Array]]) -> None:
    print("## Inner loops: the same poles, other eigenvectors\n")
    header = ["design", "channel", "pole error (rel.)", "cond(X)", "abs det X", "‖K‖_F",
              "max angle to uavform's"]  # fmt: skip
    rows = [[r["design"], r["channel"], f"{r['pole_error']:.1e}", f"{r['cond']:.2f}",
             f"{r['det']:.3e}", f"{r['gain_norm']:.3f}", f"{r['max_angle']:.1f}°"]
            for r in inner_loop_rows(sc, des)]  # fmt: skip
    table(header, rows)


def print_formation(sc: Scenario, des: dict[str, dict[str, Array]]) -> None:
    print("## The formation (γ = 6; margins [1/s] continuous / sampled at dt = 0.02 s)\n")
    res = formation_rows(sc, des)
    weights = [f"weights ×{k:g}" for k in SCALES]

    def pair(a: Any, b: Any, spec: str = ".4f") -> str:
        return f"{fmt(a, spec)} / {fmt(b, spec)}"

    rows = []
    for r in res:
        g, gs = r["gamma"], r["gamma sampled"]
        rows.append(
            [r["design"]]
            + [pair(r[f"margin x{k:g}"], r[f"sampled x{k:g}"], "+.6f") for k in SCALES]
            + [pair(r["scale"], r["scale sampled"]),
               f"{fmt(g[0])} … {fmt(g[1], '.3f')} / {fmt(gs[0])} … {fmt(gs[1], '.3f')}"]
        )  # fmt: skip
    table(["design", *weights, "largest stable scale", "stable γ window"], rows)
    print("Continuous margin by channel, lon / lat:\n")
    rows = [[r["design"]] + [pair(r[f"channels x{k:g}"]["lon"], r[f"channels x{k:g}"]["lat"],
                                  "+.6f") for k in SCALES] for r in res]  # fmt: skip
    table(["design", *weights], rows)


def print_transfer(sc: Scenario, des: dict[str, dict[str, Array]]) -> None:
    print("## The inner loop as the formation sees it: ‖T(jω) − T_uavform(jω)‖, lon / lat\n")
    omegas = (0.0, 0.15, 0.25, 0.5, 1.0, 1.5, 3.0)
    ref = [tracking_transfer(sc, des["uavform"], max(w, 1e-9)) for w in omegas]
    rows = []
    for name in des:
        cells = [name]
        for w, t_ref in zip(omegas, ref, strict=True):
            d = tracking_transfer(sc, des[name], max(w, 1e-9)) - t_ref
            cells.append(f"{np.linalg.norm(d[:2, :2], 2):.3f} / {abs(d[2, 2]):.1e}")
        rows.append(cells)
    rows.append(["‖T_uavform‖, lon", *(f"{np.linalg.norm(t[:2, :2], 2):.3f}" for t in ref)])
    table(["design", *(f"ω = {w:g} rad/s" for w in omegas)], rows)


def print_first_order(sc: Scenario, des: dict[str, dict[str, Array]]) -> None:
    print("## First order: ds/dλ and κ of the placed poles in A − λ M (γ = 6)\n")
    res = sensitivity_rows(sc, des)
    by = {(r["design"], r["channel"]): r["modes"] for r in res}
    rows = []
    for ch in ("lon", "lat"):
        for mode in by[("uavform", ch)]:
            cells = [fmt(mode["pole"], ".1f"), ch]
            for name in des:
                other = by[(name, ch)]
                j = int(np.argmin([abs(o["pole"] - mode["pole"]) for o in other]))
                cells.append(f"{fmt(other[j]['ds'], '.2f')}, {other[j]['kappa']:.0f}")
            rows.append(cells)
    table(["pole", "channel", *(f"{n}: ds/dλ, κ" for n in des)], rows)
    print("First crossing of the imaginary axis (λ̂ = min −Re s / Re ds/dλ; λ* measured):\n")
    rows = [[r["design"], r["channel"], fmt(r["predicted"]), fmt(r["measured"]),
             fmt(None if r["measured"] is None else r["measured"] / 0.06, ".3f")]
            for r in res]  # fmt: skip
    table(["design", "channel", "first order λ̂", "measured λ*", "λ* / 0.06"], rows)


def main() -> None:
    sc = Scenario.paper()
    check_augmentation(sc)
    des, knv0 = designs(sc)
    print(f"scipy place_poles(method='KNV0'): {knv0}\n")
    print_inner_loops(sc, des)
    print_formation(sc, des)
    print_transfer(sc, des)
    print_first_order(sc, des)


if __name__ == "__main__":
    main()
