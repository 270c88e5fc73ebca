"""The ``[formation]`` table (slot offsets ``s_i``) and the ``[topology]`` table (who hears
whom), docs/scenarios.md and docs/guidance.md."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..topology import Topology
from ._parse import FloatArray, angle, as_float, as_table, check_keys, choice, fail, integer, rows
from ._strict import Strict
from .names import FRAME, FRAMES, SPEC_DEFAULTS, name_of


@dataclass
class Formation(Strict):
    """Slot offsets ``s_i`` (one row per UAV). ``frame="ground"``: offsets in G (north, east,
    up). ``frame="velocity"``: offsets in formation axes (x forward along the course, y left,
    z up) that turn with the formation's course."""

    offsets: FloatArray
    frame: str = name_of(SPEC_DEFAULTS.frame)

    def __post_init__(self) -> None:
        self.offsets = np.asarray(self.offsets, dtype=np.float64)

    @staticmethod
    def axes_to_ground(offsets_fla: Any, heading: float) -> FloatArray:
        """Offsets given in (forward, left, up) axes whose forward axis points at
        ``heading`` [rad from north], expressed in G (north, east, up)."""
        o = np.asarray(offsets_fla, dtype=np.float64)
        c, s = math.cos(heading), math.sin(heading)
        return np.stack([o[:, 0] * c + o[:, 1] * s, o[:, 0] * s - o[:, 1] * c, o[:, 2]], axis=1)

    @classmethod
    def from_dict(cls, table: Mapping[str, Any], where: str) -> Formation:
        """``axes_heading`` (or ``axes_heading_deg``) gives ground-frame offsets in formation
        axes pointing at that heading; they are stored in G."""
        t = as_table(table, where)
        check_keys(t, {"frame", "offsets", "axes_heading", "axes_heading_deg"}, {"offsets"}, where)
        frame = choice(t.get("frame", cls.frame), f"{where}.frame", FRAMES)
        offsets = rows(t["offsets"], f"{where}.offsets")
        heading = cls.axes_heading_of(t, where)
        if heading is not None:
            if frame != "ground":
                fail(f"{where}.axes_heading", "only with frame = 'ground'")
            offsets = cls.axes_to_ground(offsets, heading)
        return cls(offsets, frame)

    @staticmethod
    def axes_heading_of(table: Mapping[str, Any], where: str) -> float | None:
        """The table's ``axes_heading`` [rad] (or ``axes_heading_deg``), None without one.
        A file's ``set_offsets`` events are read in the same axes (docs/scenarios.md)."""
        if "axes_heading" in table or "axes_heading_deg" in table:
            heading = angle(table, "axes_heading", where, None)
            if "axes_heading" in table and not abs(heading) <= 2.0 * math.pi:
                # Turned into ground-frame offsets here, so refused here: no heading needs
                # more than a turn, and 55.3 meant in degrees would point the axes anywhere.
                fail(
                    f"{where}.axes_heading",
                    f"{heading:g} rad is beyond ±2π: axes_heading takes radians; write "
                    f"axes_heading_deg = {heading:g} if it is meant in degrees",
                )
            return heading
        return None

    def to_dict(self) -> dict[str, Any]:
        return {"frame": self.frame, "offsets": np.asarray(self.offsets, dtype=float).tolist()}

    def to_spec(self, spec: Any, where: str = "formation") -> None:
        offsets = rows(self.offsets, f"{where}.offsets")
        spec.offsets = np.ascontiguousarray(offsets.T)
        spec.frame = FRAME[choice(self.frame, f"{where}.frame", FRAMES)]


def topology_from_dict(table: Mapping[str, Any], where: str, n_uavs: int) -> Topology:
    """``edges`` are ``[j, i]`` (UAV i hears UAV j, weight ``weight``) or ``[j, i, w]``."""
    t = as_table(table, where)
    check_keys(t, {"n", "edges", "weight"}, {"n", "edges"}, where)
    n = integer(t["n"], f"{where}.n")
    # Checked here, before the graph is built: the C++ graph allocates n × n.
    if n != n_uavs:
        fail(f"{where}.n", f"{n} but uavs has {n_uavs} entries")
    raw = t["edges"]
    if not isinstance(raw, (list, tuple)):
        fail(f"{where}.edges", "expected a list of [j, i] or [j, i, weight] (i hears j)")
    default_w = as_float(t.get("weight", 1.0), f"{where}.weight")
    edges = []
    for k, e in enumerate(raw):
        we = f"{where}.edges[{k}]"
        if not isinstance(e, (list, tuple)) or len(e) not in (2, 3):
            fail(we, "expected [j, i] or [j, i, weight] (i hears j)")
        w = as_float(e[2], f"{we}[2]") if len(e) == 3 else default_w
        edges.append((integer(e[0], f"{we}[0]"), integer(e[1], f"{we}[1]"), w))
    try:
        return Topology.from_edges(n, edges)
    except ValueError as exc:
        fail(f"{where}.edges", str(exc))


def topology_to_dict(topology: Topology) -> dict[str, Any]:
    return {"n": topology.n, "edges": [[j, i, w] for j, i, w in topology.edges]}


def topology_to_spec(topology: Any, spec: Any, where: str = "topology") -> None:
    if not isinstance(topology, Topology):
        fail(where, f"expected uavform.Topology, got {type(topology).__name__}")
    spec.topology = topology._core
