"""The paper system's runs and analyses against their stored reference series, within the
tolerances stated in reference_series.TOLERANCES (docs/testing.md): what changes the physics or
a random stream fails; what a compiler, Eigen or libm does to rounding passes."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
import reference_series as ref


@pytest.fixture(scope="module")
def current() -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    return ref.compute()


_STORED, _TEXTS = ref.read()


def test_every_stored_quantity_has_a_tolerance() -> None:
    assert {ref.kind_of(k) for k in _STORED} <= set(ref.TOLERANCES)
    # and every case of today's list is stored (a new case needs --write)
    assert {k.split("/")[1] for k in _STORED if k.startswith("run/")} == set(ref.variants())


@pytest.mark.parametrize("key", sorted(_STORED))
def test_quantity_matches_its_reference(
    current: tuple[dict[str, np.ndarray], Any], key: str
) -> None:
    actual, expected = current[0][key], _STORED[key]
    assert actual.shape == expected.shape, f"{key}: shape {actual.shape} != {expected.shape}"
    atol, rtol = ref.TOLERANCES[ref.kind_of(key)]
    assert np.array_equal(np.isnan(actual), np.isnan(expected)), f"{key}: None/NaN differ"
    ok = ~np.isnan(expected)
    dev = np.abs(actual[ok] - expected[ok])
    bound = atol + rtol * np.abs(expected[ok])
    worst = int(np.argmax(dev - bound)) if dev.size else 0
    assert np.all(dev <= bound), (
        f"{key}: deviates by {dev.flat[worst]:.3g} (tolerance {bound.flat[worst]:.3g}) at flat "
        f"index {worst}; expected {expected[ok].flat[worst]!r}, got {actual[ok].flat[worst]!r}"
    )


@pytest.mark.parametrize("case", sorted(ref.variants()))
def test_status_and_reason_match(current: tuple[Any, dict[str, Any]], case: str) -> None:
    assert current[1][case] == _TEXTS[case]


def test_stability_verdict_matches(current: tuple[Any, dict[str, Any]]) -> None:
    assert current[1]["stability"] == _TEXTS["stability"]


def test_tolerances_catch_a_change_of_the_physics() -> None:
    """The regression is not vacuous: γ changed by 1 % (or another seed) moves every run's
    series far beyond the tolerances."""
    import uavform

    sc = ref.scenario({"guidance.gamma": 6.06})
    r = uavform.simulate(sc, seed=7)
    keep = ref._kept(len(r.time))
    atol, rtol = ref.TOLERANCES["position"]
    expected = _STORED["run/paper/position"]
    assert np.max(np.abs(r.position[keep] - expected) - rtol * np.abs(expected)) > 1e3 * atol
    other = uavform.simulate(ref.scenario({}), seed=8)
    atol, rtol = ref.TOLERANCES["formation_error"]
    expected = _STORED["run/paper/formation_error"]
    assert np.max(np.abs(other.formation_error[keep] - expected)) > 1e3 * atol
