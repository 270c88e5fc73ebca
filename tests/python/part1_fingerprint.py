"""Fingerprints of the paper system's results: the paper run's arrays under every loop option, a Monte
Carlo summary and a stability report. ``python tests/python/part1_fingerprint.py --write``
records them (done once, on the code before the loop was split into phases);
tests/python/test_part1_hashes.py recomputes them and requires bit-identical values."""

from __future__ import annotations

import hashlib
import json
import sys
from pathlib import Path

import numpy as np
import uavform

DATA = Path(__file__).parent / "data" / "part1_hashes.json"

_ARRAYS = ("time", "position", "airspeed", "flight_path_angle", "course", "pitch", "heading",
           "bank", "slot_error", "formation_error", "cross_coupled_error")  # fmt: skip


def _digest(arrays: list[np.ndarray]) -> str:
    h = hashlib.sha256()
    for a in arrays:
        a = np.ascontiguousarray(np.asarray(a, dtype=np.float64))
        h.update(str(a.shape).encode())
        h.update(a.tobytes())
    return h.hexdigest()


def _run_digest(r: uavform.SimulationResult) -> dict[str, object]:
    return {
        "arrays": _digest([getattr(r, k) for k in _ARRAYS]),
        "status": r.status,
        "reason": r.reason,
        "settling_time": r.settling_time,
        # A diverged run has none (None); the fingerprints recorded the core's 0.0 for it.
        "steady_state_error": (r.steady_state_error or 0.0).hex(),
    }


def variants() -> dict[str, dict[str, object]]:
    """Scenario overrides that together exercise every branch of the loop."""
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
        "leader_bias": {
            "noise.bias": [[0.5, 0.0, 0.0]] + [[0.0, 0.0, 0.0]] * 4,
            "duration": 60.0,
        },  # fmt: skip
        "leader_bias_point_mass": {
            "noise.bias": [[0.5, 0.0, 0.0]] + [[0.0, 0.0, 0.0]] * 4,
            "plant": "point_mass",
            "duration": 60.0,
        },  # fmt: skip
        "diverging_e1": {"guidance.gamma": -6.0},
        "nonlinear_diverging": {"plant": "nonlinear", "guidance.gamma": -6.0, "duration": 80.0},
    }


def _scenario(overrides: dict[str, object]) -> uavform.Scenario:
    from uavform.montecarlo import apply_overrides

    sc = apply_overrides(uavform.Scenario.paper(), overrides)
    if "noise.bias" in overrides:  # the leader variant
        from uavform.scenario import Leader

        sc.guidance.leader = Leader(position=np.array([20.0, 5.0, 500.0]),
                                    velocity=np.array([21.63, 31.24, 0.0]),
                                    weights=np.array([0.3, 0.0, 0.0, 0.0, 0.0]))  # fmt: skip
    return sc


def compute() -> dict[str, object]:
    out: dict[str, object] = {}
    for name, ov in variants().items():
        out[f"run/{name}"] = _run_digest(uavform.simulate(_scenario(ov), seed=7))
    mc = uavform.monte_carlo(
        _scenario({"duration": 60.0}), runs=12, seed=3, workers=1, progress=False,
        variants={"off": {"sync.mode": "off"}, "est": {"sync.mode": "estimator"}},
    )  # fmt: skip
    s = mc.summary
    out["montecarlo/summary"] = _digest([s[c].to_numpy(dtype=float) for c in s.columns
                                         if s[c].dtype.kind == "f"])  # fmt: skip
    out["montecarlo/steady_state_error"] = _digest([mc.metric("steady_state_error")])
    out["noise_covariance/paper"] = _digest([uavform.noise_covariance(uavform.Scenario.paper())])
    rep = uavform.analyze_stability(uavform.Scenario.paper())
    out["stability/report"] = hashlib.sha256(
        json.dumps(rep.to_dict(), sort_keys=True, default=repr).encode()
    ).hexdigest()
    out["stability/stable"] = bool(rep.stable)
    return out


if __name__ == "__main__":
    result = compute()
    if "--write" in sys.argv:
        DATA.write_text(json.dumps(result, indent=1, sort_keys=True) + "\n")
    print(json.dumps(result, indent=1, sort_keys=True))
