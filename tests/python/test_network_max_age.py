"""The automatic ``comm.max_age`` (docs/network.md, "Forgetting a silent neighbour"): a lost UAV
is forgotten by its neighbours, a working link never is; the value is what the file, the
spec, the CLI summary, the stability analysis and Monte Carlo variants see."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import uavform
from uavform import _core
from uavform._toml import read_toml
from uavform.cli.network import network_summary
from uavform.montecarlo.overrides import apply_overrides
from uavform.scenario import Comm, Event, Scenario

DATA = Path(uavform.__file__).parent / "data"


def _noise_free_paper() -> Scenario:
    sc = Scenario.paper()
    sc.noise.position_std = 0.0
    return sc


def _lost(uav: int, max_age: float | None = None) -> Scenario:
    """python/uavform/data/paper_uav_lost.toml with UAV ``uav`` lost and the noise off."""
    sc = Scenario.from_dict(read_toml(DATA / "paper_uav_lost.toml"))
    sc.noise.position_std = 0.0
    sc.events = [Event(time=100.0, kind="uav_lost", uav=uav)]
    sc.comm.max_age = max_age
    return sc


def test_lost_uav_with_the_defaults_leaves_the_others_in_shape() -> None:
    """The acceptance check: U4 lost at 100 s, noise off, comm at its defaults: the four left
    end at most 10 cm above the noise-free paper run's formation error at 200 s; never
    forgotten (max_age = inf), its dead-reckoned ghost pulls them metres out of shape."""
    ref = uavform.simulate(_noise_free_paper())
    auto = uavform.simulate(_lost(3))
    ghost = uavform.simulate(_lost(3, math.inf))
    assert ref.status == auto.status == ghost.status == "ok"
    e_ref, e_auto, e_ghost = (float(r.formation_error[-1]) for r in (ref, auto, ghost))
    assert e_auto <= e_ref + 0.10
    assert e_ghost > 1.0
    # The neighbours stop using it at the automatic age, 5 s on the ideal radio (the floor).
    assert auto.scenario.comm.effective_max_age(0.02) == 5.0
    stats = auto.link_stats
    sender = np.asarray(stats["sender"])
    assert float(np.nanmax(np.asarray(stats["max_age"], dtype=float)[sender == 3])) == 5.0


def test_working_links_are_never_forgotten() -> None:
    """A radio with delay, jitter, a period and heavy loss flies with the automatic max_age
    exactly as with inf: no working link is ever old enough to be left out."""
    sc = Scenario.paper()
    sc.duration = 60.0
    sc.comm = Comm(delay=0.3, jitter=0.2, period=0.1, loss=0.6)
    inf = sc.copy()
    inf.comm.max_age = math.inf
    a, b = uavform.simulate(sc, seed=4), uavform.simulate(inf, seed=4)
    for k in ("position", "airspeed", "course", "formation_error", "message_age"):
        assert np.array_equal(getattr(a, k), getattr(b, k), equal_nan=True), k
    limit = sc.comm.effective_max_age(sc.dt)
    assert float(np.nanmax(np.asarray(a.link_stats["max_age"], dtype=float))) < limit


def test_effective_max_age_values_and_errors() -> None:
    dt = 0.02
    assert Comm().effective_max_age(dt) == 5.0  # the floor
    assert Comm(delay=0.3, jitter=0.1, period=0.1, loss=0.5).effective_max_age(dt) == 5.0
    # ⌈(0.3 + 0.1)/dt⌉ = 20 steps, a period of 5 steps, 0.9^197 < 1e-9 < 0.9^196: m = 197.
    c = Comm(delay=0.3, jitter=0.1, period=0.1, loss=0.9)
    assert c.effective_max_age(dt) == pytest.approx((20 + 198 * 5) * dt)
    assert _core.MAX_AGE_MISS_PROBABILITY == 1e-9
    assert 0.9**197 < 1e-9 < 0.9**196
    assert Comm(max_age=3.0).effective_max_age(dt) == 3.0
    assert Comm(max_age=math.inf).effective_max_age(dt) == math.inf
    with pytest.raises(uavform.ConfigError, match=r"^comm\.delay"):
        Comm(delay=-1.0).effective_max_age(dt)
    with pytest.raises(uavform.ConfigError, match=r"^comm\.max_age"):
        Comm(max_age=0.0).effective_max_age(dt)
    with pytest.raises(uavform.ConfigError, match=r"^comm\.max_age"):
        Comm(max_age="1").effective_max_age(dt)  # type: ignore[arg-type]
    with pytest.raises(uavform.ConfigError, match=r"^dt"):
        Comm().effective_max_age(0.0)


def test_the_ideal_paper_scenario_is_still_analysed() -> None:
    """The automatic max_age is no radio setting: the stability analysis takes the paper
    scenario on the ideal network's path. A finite max_age set by hand is a radio setting:
    the analysis answers it from the loop over the radio (docs/stability.md, "A radio with a
    period and a delay"), the same loop while no working link reaches it, and refuses it
    below the largest age the radio reaches (the receivers would forget working links)."""
    sc = Scenario.paper()
    assert sc.comm.max_age is None
    ideal = uavform.analyze_stability(sc, sampled=True)
    assert ideal.stable and ideal.radio is None
    hand = sc.copy()
    hand.comm.max_age = 1.0
    lifted = uavform.analyze_stability(hand)
    assert lifted.radio is not None
    assert lifted.max_real_part == pytest.approx(ideal.max_real_part, rel=1e-9)
    hand.comm.delay = 1.5  # ages of 1.5 s: beyond it
    with pytest.raises(ValueError, match="comm.max_age"):
        uavform.analyze_stability(hand)


def test_overrides_set_and_reset_max_age() -> None:
    sc = Scenario.paper()
    one = apply_overrides(sc, {"comm.max_age": 1.5})
    assert one.comm.max_age == 1.5 and one.to_dict()["comm"]["max_age"] == 1.5
    back = apply_overrides(one, {"comm.max_age": None})
    assert back.comm.max_age is None and back.hash() == sc.hash()
    never = apply_overrides(sc, {"comm.max_age": math.inf})
    assert never.comm.max_age == math.inf
    with pytest.raises(ValueError, match="comm.max_age"):
        apply_overrides(sc, {"comm.max_age": -1.0})


def test_run_summary_states_when_a_silent_link_is_forgotten() -> None:
    sc = _lost(3)
    sc.duration = 101.0
    lines = network_summary(uavform.simulate(sc))
    assert any("forgotten after 5 s (automatic)" in x for x in lines), lines
    sc.comm = Comm(delay=0.3)
    lines = network_summary(uavform.simulate(sc))
    assert any(x.startswith("radio") and "forgotten after 5 s (automatic)" in x for x in lines)
    sc.comm = Comm(delay=0.3, period=0.1, loss=0.9)  # (15 + 198 · 5) steps
    lines = network_summary(uavform.simulate(sc))
    assert any("forgotten after 20.1 s (automatic)" in x for x in lines), lines
    sc.comm.max_age = math.inf
    lines = network_summary(uavform.simulate(sc))
    assert any("forgotten never (max_age inf)" in x for x in lines), lines
