"""Communication topology: a weighted directed graph.

Convention (written once, here): an edge ``(j, i)`` means **UAV i hears UAV j**, with
weight ``a[i, j] > 0`` in the adjacency matrix; ``a[i, i] = 0``. The Laplacian is the
in-degree one, ``L = D − A`` with ``D = diag(Σ_j a[i, j])``. In networkx terms the edge
is ``j → i`` (information flows from j to i) with attribute ``weight``.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from . import _core
from ._extras import require

FloatArray = NDArray[np.float64]


class Topology:
    """An immutable weighted digraph over UAVs ``0 … n−1`` (0-based)."""

    __slots__ = ("_core",)

    def __init__(self, core: _core.TopologyData) -> None:
        if not isinstance(core, _core.TopologyData):
            raise TypeError("use Topology.from_edges / from_adjacency / from_networkx")
        self._core = core

    @classmethod
    def from_edges(
        cls, n: int, edges: Iterable[Sequence[Any]], weight: float | Sequence[float] = 1.0
    ) -> Topology:
        """``edges`` are ``(j, i)`` pairs meaning "i hears j" (or ``(j, i, w)`` triples);
        ``weight`` is the weight of every pair, or one weight per edge."""
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)):
            raise ValueError(f"topology: n must be an integer, got {n!r}")
        edge_list = list(edges)
        if np.ndim(weight) == 0:
            weights = [float(weight)] * len(edge_list)  # type: ignore[arg-type]
        else:
            weights = [float(w) for w in weight]  # type: ignore[union-attr]
            if len(weights) != len(edge_list):
                raise ValueError(
                    f"topology: {len(weights)} weights given for {len(edge_list)} edges"
                )
        triples = []
        for k, (e, w) in enumerate(zip(edge_list, weights, strict=True)):
            if len(e) not in (2, 3):
                raise ValueError(f"topology: edges[{k}] = {e!r} must be (j, i) or (j, i, weight)")
            j, i = e[0], e[1]
            for name, v in (("j", j), ("i", i)):
                if isinstance(v, bool) or not isinstance(v, (int, np.integer)):
                    raise ValueError(
                        f"topology: edges[{k}] index {name} = {v!r} must be an integer"
                    )
            triples.append((int(j), int(i), float(e[2]) if len(e) == 3 else w))
        return cls(_core.TopologyData(int(n), triples))

    @classmethod
    def from_adjacency(cls, a: Any) -> Topology:
        """``a[i, j]`` is the weight with which UAV i hears UAV j."""
        arr = np.asarray(a, dtype=np.float64)
        if arr.ndim != 2:
            raise ValueError(f"topology: adjacency must be a 2-D matrix, got shape {arr.shape}")
        return cls(_core.TopologyData.from_adjacency(arr))

    @classmethod
    def from_networkx(cls, g: Any, weight: str = "weight", default: float = 1.0) -> Topology:
        """From a ``networkx.DiGraph`` whose edge ``j → i`` means "i hears j".

        Nodes are numbered in ``sorted(g.nodes)`` order (use integer nodes ``0 … n−1`` to
        keep the numbering)."""
        nx = require("networkx", "graph", "networkx graphs need networkx")

        if not isinstance(g, nx.DiGraph):
            raise TypeError("topology: expected a networkx.DiGraph (directed)")
        nodes = sorted(g.nodes)
        index = {v: k for k, v in enumerate(nodes)}
        edges = [
            (index[j], index[i], float(d.get(weight, default))) for j, i, d in g.edges(data=True)
        ]
        return cls.from_edges(len(nodes), edges)

    @classmethod
    def ring(cls, n: int, weight: float = 1.0, chords: Sequence[int] = ()) -> Topology:
        """Bidirectional ring, optionally with chords to the UAVs ``k`` steps away."""
        edges = set()
        for i in range(n):
            for k in (1, *chords):
                edges.add(((i + k) % n, i))
                edges.add(((i - k) % n, i))
        edges.discard((0, 0))
        return cls.from_edges(n, sorted(e for e in edges if e[0] != e[1]), weight)

    def to_networkx(self) -> Any:
        nx = require("networkx", "graph", "networkx graphs need networkx")

        g = nx.DiGraph()
        g.add_nodes_from(range(self.n))
        for j, i, w in self.edges:
            g.add_edge(j, i, weight=w)
        return g

    @property
    def n(self) -> int:
        return int(self._core.n)

    @property
    def edges(self) -> list[tuple[int, int, float]]:
        """``(j, i, weight)``: i hears j; sorted by i then j."""
        return [(int(j), int(i), float(w)) for j, i, w in self._core.edges()]

    @property
    def adjacency(self) -> FloatArray:
        return np.asarray(self._core.adjacency())

    @property
    def laplacian(self) -> FloatArray:
        return np.asarray(self._core.laplacian())

    def scaled(self, factor: float) -> Topology:
        return Topology(self._core.scaled(float(factor)))

    def has_spanning_tree(self) -> bool:
        return bool(self._core.has_spanning_tree())

    def spanning_tree_roots(self) -> list[int]:
        """The UAVs from which every UAV can be reached (empty: no spanning tree)."""
        return [int(r) for r in self._core.spanning_tree_roots()]

    # Immutable: copies share the C++ object; pickling goes through the edge list.
    def __copy__(self) -> Topology:
        return self

    def __deepcopy__(self, memo: dict[int, Any]) -> Topology:
        return self

    def __reduce__(self) -> tuple[Any, ...]:
        return (Topology.from_edges, (self.n, self.edges))

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Topology) and self.n == other.n and self.edges == other.edges

    def __hash__(self) -> int:
        return hash((self.n, tuple(self.edges)))

    def __repr__(self) -> str:
        return f"Topology(n={self.n}, edges={len(self.edges)})"


__all__ = ["Topology"]
