"""Formations of n UAVs in one call: :meth:`Scenario.build` (docs/scenarios.md, "Builders").

A shape gives the slot offsets in the formation's axes — x forward along the formation's
course, y to the left, z up, the axes :class:`Formation` uses — with **UAV 0, the leader
(the root of the chain and the star), at the origin** of every shape. A topology gives who
hears whom. The UAVs start at trim on their slots (the scenario's trim airspeed, level,
along the course), optionally displaced by a seeded normal position error.

Everything is O(n) numpy work, apart from the ``"complete"`` graph's n (n − 1) edges.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import fields
from typing import Any

import numpy as np

from ..airframe import Airframe
from ..errors import ConfigError
from ..topology import Topology
from ._parse import FloatArray, as_float, choice, fail, integer, vector
from .formation import Formation
from .names import FRAMES
from .uavs import UavInitial

#: The named shapes; any (n, 3) array of offsets in formation axes is a shape too.
SHAPES = ("v", "line_abreast", "column", "grid", "ring")
#: The named topologies; ``("ring", k)`` is the ring with k neighbours on each side.
TOPOLOGIES = ("chain", "ring", "complete", "star")
#: The default distance between neighbouring slots [m] and edge weight a_ij (the paper's).
SPACING_DEFAULT = 10.0
WEIGHT_DEFAULT = 0.02
#: The V's default half-angle: each arm 30° off the backward axis (an apex of 60°, as the
#: paper's triangle).
HALF_ANGLE_DEFAULT = math.radians(30.0)

# The fields the builder itself sets.
_BUILT = {"uavs", "formation", "topology"}


def shape_offsets(
    shape: str,
    n: int,
    spacing: float = SPACING_DEFAULT,
    half_angle: float = HALF_ANGLE_DEFAULT,
    columns: int | None = None,
) -> FloatArray:
    """The (n, 3) slot offsets of a named shape in formation axes (x forward, y left, z up)
    [m]; UAV 0 at the origin. ``spacing`` s is the distance between neighbouring slots:

    * ``"column"``: one behind the other, UAV k at (−k s, 0, 0).
    * ``"v"``: UAV 0 at the apex, then ranks of two, UAV 2r − 1 on the left arm and UAV 2r
      on the right one at r s along the arm: (−r s cos θ, ± r s sin θ, 0), θ = ``half_angle``
      (each arm's angle off the backward axis, in (0, π/2]). With n even the last rank is
      one UAV on the left arm.
    * ``"line_abreast"``: side by side, UAV 0 in the middle, then alternately left and
      right: UAV 2r − 1 at (0, r s, 0), UAV 2r at (0, −r s, 0) (the V with θ = π/2).
    * ``"grid"``: ranks of c = ``columns`` (default ⌈√n⌉) UAVs abreast, rank behind rank;
      UAV k in rank r = k // c, file f = k mod c at (−r s, −f s, 0): UAV 0 at the front
      left corner, files to its right; the last rank may be short.
    * ``"ring"``: a horizontal circle of radius R = s / (2 sin(π/n)) (neighbours a chord s
      apart) behind UAV 0: UAV k at (R (cos φ_k − 1), R sin φ_k, 0), φ_k = 2πk/n, numbered
      from the front towards the left (anticlockwise seen from above).
    """
    n = _n(n)
    s = _spacing(spacing)
    shape = choice(shape, "shape", SHAPES)
    k = np.arange(n, dtype=np.float64)
    out = np.zeros((n, 3))
    if shape == "column":
        out[:, 0] = -k * s
    elif shape in ("v", "line_abreast"):
        rank = np.ceil(k / 2.0)
        side = np.where(np.arange(n) % 2 == 1, 1.0, -1.0)
        side[0] = 0.0
        if shape == "line_abreast":
            out[:, 1] = side * rank * s
        else:
            theta = as_float(half_angle, "half_angle")
            if not 0.0 < theta <= math.pi / 2:
                fail("half_angle", f"{theta!r} must be in (0, pi/2] [rad]")
            out[:, 0] = -rank * s * math.cos(theta)
            out[:, 1] = side * rank * s * math.sin(theta)
    elif shape == "grid":
        c = math.ceil(math.sqrt(n)) if columns is None else integer(columns, "columns")
        if c < 1:
            fail("columns", f"{c} must be >= 1")
        idx = np.arange(n)
        out[:, 0] = -(idx // c) * s
        out[:, 1] = -(idx % c) * s
    else:  # ring
        if n > 1:
            radius = s / (2.0 * math.sin(math.pi / n))
            phi = 2.0 * math.pi * k / n
            out[:, 0] = radius * (np.cos(phi) - 1.0)
            out[:, 1] = radius * np.sin(phi)
            out[0] = 0.0  # exactly, whatever the rounding
    return out


def build_topology(topology: Any, n: int, weight: float = WEIGHT_DEFAULT) -> Topology:
    """The graph named by ``topology`` over n UAVs, every edge of weight ``weight`` (i hears
    j with a_ij = weight):

    * ``"chain"``: leader–follower chain, UAV i hears UAV i − 1; root UAV 0.
    * ``"ring"`` or ``("ring", k)``: UAV i hears i ± 1 … i ± k (mod n), both ways (k = 1
      by default; with n ≤ 2k + 1 it is the complete graph).
    * ``"complete"``: every UAV hears every other.
    * ``"star"``: every UAV hears UAV 0 only; root UAV 0.
    * a :class:`~uavform.Topology` of n UAVs, used as it is (``weight`` is not applied).
    """
    n = _n(n)
    if isinstance(topology, Topology):
        if topology.n != n:
            fail("topology", f"a Topology of {topology.n} UAVs, but n = {n}")
        return topology
    w = as_float(weight, "weight")
    if not w > 0.0 or not math.isfinite(w):
        fail("weight", f"{w!r} must be finite and > 0")
    k = 1
    name = topology
    if isinstance(topology, tuple):
        if len(topology) != 2 or topology[0] != "ring":
            fail("topology", f"expected ('ring', k), got {topology!r}")
        name, k = "ring", integer(topology[1], "topology[1]")
        if k < 1:
            fail("topology[1]", f"the ring's neighbours on each side, {k}, must be >= 1")
    if not isinstance(name, str) or name not in TOPOLOGIES:
        fail(
            "topology",
            f"expected one of {', '.join(TOPOLOGIES)}, ('ring', k) or a uavform.Topology, "
            f"got {topology!r}",
        )
    if name == "chain":
        return Topology.chain(n, w)
    if name == "star":
        return Topology.star(n, w)
    if name == "complete":
        return Topology.complete(n, w)
    return Topology.ring(n, w, chords=range(2, min(k, n) + 1))


def build(
    cls: Any,
    shape: Any,
    n: int,
    spacing: float = SPACING_DEFAULT,
    topology: Any = "star",
    *,
    weight: float = WEIGHT_DEFAULT,
    course: float = 0.0,
    origin: Any = None,
    frame: str = "ground",
    perturb: float = 0.0,
    seed: int = 0,
    half_angle: float | None = None,
    columns: int | None = None,
    **fields_: Any,
) -> Any:
    """The scenario ``cls(...)`` of n UAVs in ``shape`` over ``topology``; see
    :meth:`uavform.Scenario.build`."""
    n = _n(n)
    # The shapes' own parameters only with their shape, never silently ignored.
    for name, value, owner in (("half_angle", half_angle, "v"), ("columns", columns, "grid")):
        if value is not None and not (isinstance(shape, str) and shape == owner):
            fail(name, f"only with shape = {owner!r}")
    offsets = _offsets(
        shape, n, spacing, HALF_ANGLE_DEFAULT if half_angle is None else half_angle, columns
    )
    graph = build_topology(topology, n, weight)
    heading = as_float(course, "course")
    frame = choice(frame, "frame", FRAMES)
    sc = cls(uavs=[], formation=Formation(np.zeros((0, 3))), topology=graph)
    _set_fields(sc, fields_)
    airspeed = as_float(sc.trim_airspeed, "trim_airspeed")
    base = (
        np.array([0.0, 0.0, as_float(sc.trim_altitude, "trim_altitude")])
        if origin is None
        else vector(origin, "origin")
    )
    ground = Formation.axes_to_ground(offsets, heading)
    positions = base + ground
    sigma = as_float(perturb, "perturb")
    if not sigma >= 0.0 or not math.isfinite(sigma):
        fail("perturb", f"{sigma!r} must be finite and >= 0 [m]")
    seed = integer(seed, "seed")
    if seed < 0:
        fail("seed", f"{seed} must be >= 0")
    if sigma > 0.0:
        rng = np.random.default_rng(seed)
        positions = positions + rng.normal(0.0, sigma, size=(n, 3))
    sc.uavs = [UavInitial(p.copy(), airspeed, 0.0, heading) for p in positions]  # own rows
    sc.formation = Formation(ground if frame == "ground" else offsets, frame)
    return sc.validate()


def _n(n: Any) -> int:
    n = integer(n, "n")
    if n < 1:
        fail("n", f"{n} must be >= 1")
    return n


def _spacing(spacing: Any) -> float:
    s = as_float(spacing, "spacing")
    if not s > 0.0 or not math.isfinite(s):
        fail("spacing", f"{s!r} must be finite and > 0 [m]")
    return s


def _offsets(shape: Any, n: int, spacing: Any, half_angle: Any, columns: Any) -> FloatArray:
    if isinstance(shape, str):
        if shape not in SHAPES:
            fail("shape", f"expected one of {', '.join(SHAPES)} or an (n, 3) array, got {shape!r}")
        return shape_offsets(shape, n, spacing, half_angle, columns)
    try:
        arr = np.array(shape, dtype=np.float64)
    except (TypeError, ValueError):
        fail("shape", f"expected a shape name or an (n, 3) array of offsets, got {shape!r}")
    if arr.shape != (n, 3):
        fail("shape", f"offsets must be an array of shape ({n}, 3) (n = {n}), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        fail("shape", "offsets must be finite")
    return arr


def _set_fields(sc: Any, values: Mapping[str, Any]) -> None:
    from .root import SECTIONS, _airframe_from

    names = [f.name for f in fields(sc) if f.name not in _BUILT]
    for name, value in values.items():
        if name not in names:
            raise ConfigError(
                f"{name}: not a scenario field the builder takes (fields: {', '.join(names)})",
                path=name,
            )
        if name == "airframe" and not isinstance(value, Airframe):
            value = _airframe_from(value, name)
        elif name in SECTIONS and isinstance(value, Mapping):
            value = SECTIONS[name].from_dict(value, name)
        elif name == "events" and isinstance(value, list):
            value = [SECTIONS[name].from_dict(e, f"{name}[{k}]") if isinstance(e, Mapping)
                     else e for k, e in enumerate(value)]  # fmt: skip
        setattr(sc, name, value)
