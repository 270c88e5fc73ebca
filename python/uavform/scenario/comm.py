"""The ``[comm]`` table: the radio between the UAVs (docs/network.md) — message period,
delay, jitter, loss (Bernoulli or Gilbert–Elliott bursts), range, what a receiver does
with missing or old data, and per-link overrides ``[[comm.links]]``.

The defaults are an ideal network (every message arrives at once, every step), which
leaves a scenario's results exactly as without the table. ``max_age`` defaults to None, the
automatic age of :meth:`Comm.effective_max_age` (docs/network.md, "Forgetting a silent
neighbour"); it is written to a file only when set. Ranges are checked by the C++ library
(``comm.links[2].delay``, ``comm.period``, ...).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from .. import _core
from ._parse import as_float, as_table, boolean, check_keys, choice, fail, integer
from ._strict import Strict
from .names import SPEC_DEFAULTS, name_of

#: Name → C++ enum value of the enum fields of ``[comm]``.
LOSS_MODEL: dict[str, Any] = dict(_core.LossModel.__members__)
ON_LOSS: dict[str, Any] = dict(_core.OnLoss.__members__)
PLACEMENT: dict[str, Any] = dict(_core.Placement.__members__)
LOSS_MODELS = tuple(LOSS_MODEL)
ON_LOSSES = tuple(ON_LOSS)
PLACEMENTS = tuple(PLACEMENT)

_D = SPEC_DEFAULTS.comm
#: The numeric keys of ``[comm]`` that always have a value, and their defaults; ``range`` may
#: be inf. ``max_age`` (a number, inf, or None: automatic) is apart.
FLOATS: dict[str, float] = {
    k: float(getattr(_D, k))
    for k in ("period", "delay", "jitter", "loss", "p_good_to_bad", "p_bad_to_good", "loss_bad",
              "range")
}  # fmt: skip
_UNBOUNDED = {"range"}
KEYS = {*FLOATS, "max_age", "loss_model", "on_loss", "extrapolate", "placement", "links"}


def number_or_inf(value: Any, where: str) -> float:
    """A number; ``inf`` (no limit) is allowed too. Whether it is in range is checked in C++."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        fail(where, f"expected a number or inf, got {type(value).__name__} {value!r}")
    try:
        v = float(value)
    except OverflowError:
        v = math.inf
    if math.isnan(v):
        fail(where, "expected a number or inf, got nan")
    return v


def edge(value: Any, where: str) -> tuple[int, int]:
    """``[j, i]``: the link from UAV j (the sender) to UAV i, as in ``topology.edges``."""
    if isinstance(value, (str, bytes, Mapping)) or not hasattr(value, "__len__"):
        fail(where, f"expected [j, i] (UAV i hears UAV j), got {value!r}")
    if len(value) != 2:
        fail(where, f"expected [j, i] (UAV i hears UAV j), got {len(value)} numbers")
    return (integer(value[0], f"{where}[0]"), integer(value[1], f"{where}[1]"))


@dataclass
class Link(Strict):
    """A per-link override: ``edge = (j, i)`` (i hears j) with its own ``delay`` [s] and/or
    ``loss`` probability (None: the ``[comm]`` value)."""

    edge: tuple[int, int]
    delay: float | None = None
    loss: float | None = None

    @classmethod
    def from_dict(cls, table: Mapping[str, Any], where: str) -> Link:
        t = as_table(table, where)
        check_keys(t, {"edge", "delay", "loss"}, {"edge"}, where)
        return cls(
            edge=edge(t["edge"], f"{where}.edge"),
            delay=as_float(t["delay"], f"{where}.delay") if "delay" in t else None,
            loss=as_float(t["loss"], f"{where}.loss") if "loss" in t else None,
        )

    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {"edge": [int(self.edge[0]), int(self.edge[1])]}
        if self.delay is not None:
            d["delay"] = float(self.delay)
        if self.loss is not None:
            d["loss"] = float(self.loss)
        return d

    def to_spec(self, where: str) -> Any:
        j, i = edge(self.edge, f"{where}.edge")
        delay = None if self.delay is None else as_float(self.delay, f"{where}.delay")
        loss = None if self.loss is None else as_float(self.loss, f"{where}.loss")
        return _core.LinkOverride(j, i, delay, loss)


@dataclass
class Comm(Strict):
    """The radio (docs/network.md). ``period`` [s] 0: a message every control step;
    ``delay``, ``jitter`` [s]; ``loss`` per message (``loss_model`` ``"bernoulli"``) or a
    Gilbert–Elliott chain (``p_good_to_bad``, ``p_bad_to_good`` per message, ``loss_bad`` in
    the bad state); ``range`` [m] (inf: unlimited); ``on_loss`` ``"hold"`` | ``"drop"``;
    ``max_age`` [s] (inf: never forget; None, the default: automatic, see
    :meth:`effective_max_age`); ``extrapolate`` (dead reckoning of received positions);
    ``placement`` ``"transmitted"`` | ``"all"``; ``links`` per-link overrides."""

    period: float = FLOATS["period"]
    delay: float = FLOATS["delay"]
    jitter: float = FLOATS["jitter"]
    loss: float = FLOATS["loss"]
    loss_model: str = name_of(_D.loss_model)
    p_good_to_bad: float = FLOATS["p_good_to_bad"]
    p_bad_to_good: float = FLOATS["p_bad_to_good"]
    loss_bad: float = FLOATS["loss_bad"]
    range: float = FLOATS["range"]
    on_loss: str = name_of(_D.on_loss)
    max_age: float | None = None
    extrapolate: bool = bool(_D.extrapolate)
    placement: str = name_of(_D.placement)
    links: list[Link] = field(default_factory=list)

    def is_default(self) -> bool:
        """An ideal network: the table is left out of a written scenario."""
        return self.to_dict() == Comm().to_dict()

    @classmethod
    def from_dict(cls, table: Mapping[str, Any], where: str) -> Comm:
        t = as_table(table, where)
        check_keys(t, KEYS, set(), where)
        nums = {
            k: (number_or_inf if k in _UNBOUNDED else as_float)(t[k], f"{where}.{k}")
            for k in FLOATS
            if k in t
        }
        max_age = number_or_inf(t["max_age"], f"{where}.max_age") if "max_age" in t else None
        raw_links = t.get("links", [])
        if not isinstance(raw_links, list):
            fail(f"{where}.links", "expected an array of tables [[comm.links]]")
        return cls(
            **nums,
            max_age=max_age,
            loss_model=choice(t.get("loss_model", cls.loss_model), f"{where}.loss_model",
                              LOSS_MODELS),
            on_loss=choice(t.get("on_loss", cls.on_loss), f"{where}.on_loss", ON_LOSSES),
            extrapolate=boolean(t.get("extrapolate", cls.extrapolate), f"{where}.extrapolate"),
            placement=choice(t.get("placement", cls.placement), f"{where}.placement", PLACEMENTS),
            links=[Link.from_dict(x, f"{where}.links[{k}]") for k, x in enumerate(raw_links)],
        )  # fmt: skip

    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {k: float(getattr(self, k)) for k in FLOATS}
        if self.max_age is not None:  # None (automatic) is left out of the file
            d["max_age"] = float(self.max_age)
        d.update(
            loss_model=self.loss_model,
            on_loss=self.on_loss,
            extrapolate=bool(self.extrapolate),
            placement=self.placement,
        )
        if self.links:
            d["links"] = [x.to_dict() for x in self.links]
        return d

    def to_spec(self, spec: Any, where: str = "comm") -> None:
        c = spec.comm  # a reference to the spec's member
        for k in FLOATS:
            parse = number_or_inf if k in _UNBOUNDED else as_float
            setattr(c, k, parse(getattr(self, k), f"{where}.{k}"))
        c.max_age = (
            None if self.max_age is None else number_or_inf(self.max_age, f"{where}.max_age")
        )
        c.loss_model = LOSS_MODEL[choice(self.loss_model, f"{where}.loss_model", LOSS_MODELS)]
        c.on_loss = ON_LOSS[choice(self.on_loss, f"{where}.on_loss", ON_LOSSES)]
        c.extrapolate = boolean(self.extrapolate, f"{where}.extrapolate")
        c.placement = PLACEMENT[choice(self.placement, f"{where}.placement", PLACEMENTS)]
        if not isinstance(self.links, list):
            fail(f"{where}.links", f"expected a list of uavform.scenario.Link, got {self.links!r}")
        out = []
        for q, x in enumerate(self.links):
            if not isinstance(x, Link):
                fail(f"{where}.links[{q}]", f"expected uavform.scenario.Link, got {x!r}")
            out.append(x.to_spec(f"{where}.links[{q}]"))
        c.links = out

    def effective_max_age(self, dt: float) -> float:
        """The age [s] beyond which a receiver forgets a link at control step ``dt``:
        ``max_age`` when set, else the automatic one (docs/network.md, "Forgetting a silent
        neighbour"). ConfigError names the field of an invalid value."""
        spec = _core.ScenarioSpec()
        self.to_spec(spec)
        return float(_core.effective_max_age(spec.comm, as_float(dt, "dt")))


__all__ = ["Comm", "LOSS_MODELS", "Link", "ON_LOSSES", "PLACEMENTS"]
