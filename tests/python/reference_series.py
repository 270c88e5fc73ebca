"""Reference series of the paper system's runs, compared within stated tolerances.

``python tests/python/reference_series.py --write`` flies every case and stores its series
(every ``_SAMPLES``-th record, the last one always), its scalars and the analyses' numbers in
tests/python/data/reference_series.npz; tests/python/test_reference_series.py flies them again
and compares. The tolerances (``TOLERANCES``, docs/testing.md) are far below any change of the
physics or of a random stream (millimetres and microradians at least) and far above what a
compiler, Eigen or libm change does to a run (rounding, about 1e-12 relative, amplified by the
loop): the regression holds across builds, while a run's bit-exact determinism (any worker
count, executor or resume) is tested within one build by the tests of each of those.

Re-record only for a change of results that is meant, and say why in the commit: a new random
generator, a corrected equation.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

import numpy as np
import uavform

DATA = Path(__file__).parent / "data" / "reference_series.npz"

#: Records kept per series (evenly spaced, the last included).
_SAMPLES = 60

#: (atol, rtol) per stored quantity: |actual - expected| <= atol + rtol |expected|.
TOLERANCES: dict[str, tuple[float, float]] = {
    "time": (1e-9, 0.0),
    "position": (1e-6, 1e-9),  # m
    "airspeed": (1e-8, 1e-9),  # m/s
    "flight_path_angle": (1e-9, 1e-9),  # rad
    "course": (1e-9, 1e-9),
    "pitch": (1e-9, 1e-9),
    "heading": (1e-9, 1e-9),
    "bank": (1e-9, 1e-9),
    "slot_error": (1e-6, 1e-9),  # m
    "formation_error": (1e-6, 1e-9),
    "cross_coupled_error": (1e-6, 1e-9),
    "settling_time": (1e-9, 0.0),  # s; a threshold crossing, one record apart at worst
    "steady_state_error": (1e-9, 1e-7),  # m
    "diverged_at": (1e-9, 0.0),  # s
    "montecarlo": (1e-9, 1e-7),  # the study's metrics (m, s)
    "noise_covariance": (1e-12, 1e-7),  # m^2
    "stability": (1e-12, 1e-7),  # the report's numbers (1/s, rad/s)
    "critical_gamma": (1e-5, 0.0),  # s; bisected to 1e-6 of the scanned range
}

SERIES = ("time", "position", "airspeed", "flight_path_angle", "course", "pitch", "heading",
          "bank", "slot_error", "formation_error", "cross_coupled_error")  # fmt: skip


def variants() -> dict[str, dict[str, object]]:
    """Scenario overrides that together exercise every branch of the paper system's loop."""
    bias = [[0.5, 0.0, 0.0]] + [[0.0, 0.0, 0.0]] * 4
    return {
        "paper": {},
        "paper_estimator": {"sync.mode": "estimator"},
        "paper_acceleration": {"sync.mode": "acceleration"},
        "nonlinear_estimator": {"plant": "nonlinear", "sync.mode": "estimator", "duration": 40.0},
        "point_mass": {"plant": "point_mass"},
        "integrated": {"guidance.conversion": "integrated", "duration": 60.0},
        "velocity_frame_substeps": {
            "formation.frame": "velocity",
            "substeps": 3,
            "duration": 60.0,
            "record_every": 7,
        },  # fmt: skip
        "velocity_noise": {"noise.velocity_std": 0.2, "duration": 50.0},
        "leader_bias": {"noise.bias": bias, "duration": 60.0},
        "leader_bias_point_mass": {"noise.bias": bias, "plant": "point_mass", "duration": 60.0},
        "diverging_e1": {"guidance.gamma": -6.0},
        "nonlinear_diverging": {"plant": "nonlinear", "guidance.gamma": -6.0, "duration": 80.0},
    }


def scenario(overrides: dict[str, object]) -> uavform.Scenario:
    from uavform.montecarlo import apply_overrides
    from uavform.scenario import Leader

    sc = apply_overrides(uavform.Scenario.paper(), overrides)
    if "noise.bias" in overrides:  # the leader variants
        sc.guidance.leader = Leader(position=np.array([20.0, 5.0, 500.0]),
                                    velocity=np.array([21.63, 31.24, 0.0]),
                                    weights=np.array([0.3, 0.0, 0.0, 0.0, 0.0]))  # fmt: skip
    return sc


def _kept(n_records: int) -> np.ndarray:
    return np.unique(np.linspace(0, n_records - 1, min(n_records, _SAMPLES)).round().astype(int))


def _number(x: float | None) -> float:
    return np.nan if x is None else float(x)


def compute() -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """The stored quantities: arrays by ``case/name`` and the runs' texts (status, reason)."""
    arrays: dict[str, np.ndarray] = {}
    texts: dict[str, Any] = {}
    for name, ov in variants().items():
        r = uavform.simulate(scenario(ov), seed=7)
        keep = _kept(len(r.time))
        for s in SERIES:
            arrays[f"run/{name}/{s}"] = np.asarray(getattr(r, s), dtype=np.float64)[keep]
        for s in ("settling_time", "steady_state_error", "diverged_at"):
            arrays[f"run/{name}/{s}"] = np.array(_number(getattr(r, s)))
        texts[name] = {"status": r.status, "reason": r.reason, "records": len(r.time)}
    mc = uavform.monte_carlo(
        scenario({"duration": 60.0}), runs=12, seed=3, workers=1, progress=False,
        variants={"off": {"sync.mode": "off"}, "est": {"sync.mode": "estimator"}},
    )  # fmt: skip
    for metric in ("steady_state_error", "settling_time"):
        arrays[f"montecarlo/{metric}"] = np.asarray(mc.metric(metric), dtype=np.float64)
    arrays["noise_covariance/paper"] = np.asarray(
        uavform.noise_covariance(uavform.Scenario.paper()), dtype=np.float64
    )
    rep = uavform.analyze_stability(uavform.Scenario.paper())
    ev = np.asarray(rep.eigenvalues)
    arrays["stability/max_real_part"] = np.array(float(rep.max_real_part))
    arrays["stability/spectral_radius"] = np.array(float(rep.spectral_radius))
    # As multisets: the order of (nearly) repeated eigenvalues is the solver's business.
    arrays["stability/eigenvalue_real"] = np.sort(ev.real)
    arrays["stability/eigenvalue_abs_imag"] = np.sort(np.abs(ev.imag))
    gamma = uavform.critical_gamma(uavform.Scenario.paper())
    arrays["critical_gamma/paper"] = np.array(_number(gamma))
    texts["stability"] = {"stable": bool(rep.stable)}
    return arrays, texts


def kind_of(key: str) -> str:
    """The tolerance class of a stored key."""
    head, _, tail = key.rpartition("/")
    if key.startswith("run/"):
        return tail
    return head.split("/")[0] if head else tail


def write() -> None:
    arrays, texts = compute()
    arrays["texts"] = np.array(json.dumps(texts, sort_keys=True))
    np.savez_compressed(DATA, **arrays)  # type: ignore[arg-type]


def read() -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    with np.load(DATA) as f:
        arrays = {k: f[k] for k in f.files if k != "texts"}
        texts = json.loads(str(f["texts"]))
    return arrays, texts


if __name__ == "__main__":
    if "--write" in sys.argv:
        write()
        print(f"wrote {DATA} ({DATA.stat().st_size} bytes)")
