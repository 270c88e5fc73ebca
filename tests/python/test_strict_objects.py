"""Strict scenario objects: setting a name that is not a field is an AttributeError naming
the fields, on every section class; copies, pickles and dataclasses.replace still work."""

from __future__ import annotations

import copy
import dataclasses
import pickle
from collections.abc import Callable
from typing import Any

import pytest
import uavform
from uavform import scenario as S
from uavform.scenario._strict import Strict

_PAPER = uavform.Scenario.paper()
_FACTORIES: dict[str, Callable[[], Any]] = {
    "Scenario": _PAPER.copy,
    "UavInitial": lambda: copy.deepcopy(_PAPER.uavs[0]),
    "Formation": lambda: copy.deepcopy(_PAPER.formation),
    "Guidance": S.Guidance,
    "Leader": lambda: S.Leader([0.0, 0.0, 500.0], [38.0, 0.0, 0.0], [1.0, 0, 0, 0, 0]),
    "Segment": lambda: S.Segment("turn", duration=10.0, rate=0.05),
    "Avoidance": lambda: S.Avoidance(radius=5.0, gain=1.0),
    "Noise": lambda: S.Noise(position_std=1.0),
    "Sync": lambda: S.Sync(mode="estimator"),
    "ServoSpec": S.ServoSpec,
    "Comm": lambda: S.Comm(delay=0.1),
    "Link": lambda: S.Link(edge=(0, 1), delay=0.2),
    "Event": lambda: S.Event(time=10.0, kind="set_gamma", gamma=5.0),
    "Wind": lambda: S.Wind(steady=[1.0, 2.0, 0.0]),
    "Gust": lambda: S.Gust(start=5.0, length=50.0, amplitude=[0.0, 3.0, 0.0]),
    "Turbulence": S.Turbulence,
}
SECTION_CLASSES = list(_FACTORIES)


def test_every_section_class_is_strict() -> None:
    """Every dataclass the scenario package exports derives from Strict."""
    exported = {name for name in S.__all__ if dataclasses.is_dataclass(getattr(S, name))}
    assert exported == set(SECTION_CLASSES)
    assert all(issubclass(getattr(S, name), Strict) for name in exported)


@pytest.mark.parametrize("name", SECTION_CLASSES)
def test_unknown_attribute_raises_naming_the_fields(name: str) -> None:
    obj = _FACTORIES[name]()
    fields = [f.name for f in dataclasses.fields(obj)]
    with pytest.raises(AttributeError) as exc:
        obj.no_such_field = 1.0
    msg = str(exc.value)
    assert msg.startswith(f"{name} has no field 'no_such_field'; fields: ")
    assert msg.split("fields: ", 1)[1].split(", ") == fields
    assert not hasattr(obj, "no_such_field")


@pytest.mark.parametrize("name", SECTION_CLASSES)
def test_fields_still_settable_and_copies_work(name: str) -> None:
    obj = _FACTORIES[name]()
    first = dataclasses.fields(obj)[0].name
    value = getattr(obj, first)
    setattr(obj, first, value)  # a field is set as before
    for other in (
        copy.deepcopy(obj),
        copy.copy(obj),
        pickle.loads(pickle.dumps(obj)),
        dataclasses.replace(obj),
    ):
        assert type(other) is type(obj)
        with pytest.raises(AttributeError, match="has no field 'typo'"):
            other.typo = 0
        assert repr(other) == repr(obj)  # the same content (the dataclass repr, recursive)


def test_the_typo_of_the_example() -> None:
    sc = uavform.Scenario.paper()
    with pytest.raises(AttributeError, match=r"Guidance has no field 'gama'; fields: gamma, "):
        sc.guidance.gama = 5.0
    assert sc.guidance.gamma == 6.0
    sc.guidance.gamma = 5.0
    assert sc.guidance.gamma == 5.0
    with pytest.raises(AttributeError, match="Scenario has no field 'durration'"):
        sc.durration = 10.0
    with pytest.raises(AttributeError):
        sc.n = 3  # a read-only property is not a field


def test_scenario_round_trips_and_runs_after_copies() -> None:
    sc = uavform.Scenario.paper()
    sc.duration = 2.0
    for other in (sc.copy(), pickle.loads(pickle.dumps(sc))):
        assert other == sc and other.hash() == sc.hash()
        r = uavform.simulate(other, seed=1)
        assert r.status == "ok"


def test_property_with_setter_is_settable() -> None:
    """The mechanism: a property with a setter counts as settable; one without does not."""

    @dataclasses.dataclass
    class Box(Strict):
        width: float = 1.0

        @property
        def half(self) -> float:
            return self.width / 2

        @half.setter
        def half(self, value: float) -> None:
            self.width = 2 * value

        @property
        def area(self) -> float:
            return self.width**2

    b = Box()
    b.half = 3.0
    assert b.width == 6.0
    with pytest.raises(AttributeError):
        b.area = 1.0  # type: ignore[misc]
    with pytest.raises(AttributeError, match="Box has no field 'height'; fields: width"):
        b.height = 2.0


def test_immutable_objects_refuse_new_attributes() -> None:
    """Topology and Airframe are immutable (their slots hold the C++ object)."""
    for obj in (uavform.Topology.ring(3), uavform.Airframe.paper_uav()):
        with pytest.raises(AttributeError):
            obj.weight = 2.0
