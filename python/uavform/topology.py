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


def _count(n: Any) -> int:
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise ValueError(f"topology: n must be an integer >= 1, got {n!r}")
    return int(n)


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

    # ---------------------------------------------------------------- builders
    # Edge lists built with numpy and handed to the C++ graph (CSR) in one call: O(edges),
    # no n × n matrix, no per-edge Python check (the C++ constructor validates them).
    @classmethod
    def _from_arrays(cls, n: int, j: Any, i: Any, weight: float) -> Topology:
        n = _count(n)
        w = float(weight)
        jj, ii = np.asarray(j, dtype=np.int64), np.asarray(i, dtype=np.int64)
        return cls(
            _core.TopologyData(n, list(zip(jj.tolist(), ii.tolist(), [w] * jj.size, strict=True)))
        )

    @classmethod
    def ring(cls, n: int, weight: float = 1.0, chords: Sequence[int] = ()) -> Topology:
        """Bidirectional ring: UAV i hears i ± 1 (mod n) and, for each ``k`` in ``chords``,
        i ± k; a neighbour reached twice (small n) is one edge."""
        n = _count(n)
        steps = [1]
        for k in chords:
            if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or k < 1:
                raise ValueError(f"topology: ring chord {k!r} must be an integer >= 1")
            steps.append(int(k))
        i = np.arange(n, dtype=np.int64)
        offsets = np.unique(np.array([s for k in steps for s in (k, -k)], dtype=np.int64) % n)
        offsets = offsets[offsets != 0]
        jj = (i[:, None] + offsets[None, :]) % n
        return cls._from_arrays(n, jj.ravel(), np.repeat(i, offsets.size), weight)

    @classmethod
    def chain(cls, n: int, weight: float = 1.0) -> Topology:
        """Leader–follower chain: UAV i hears UAV i − 1 (i = 1 … n−1); root UAV 0."""
        n = _count(n)
        j = np.arange(n - 1, dtype=np.int64)
        return cls._from_arrays(n, j, j + 1, weight)

    @classmethod
    def star(cls, n: int, weight: float = 1.0) -> Topology:
        """Every UAV hears UAV 0 (the root), and nobody else."""
        n = _count(n)
        return cls._from_arrays(n, np.zeros(n - 1, dtype=np.int64), np.arange(1, n), weight)

    @classmethod
    def complete(cls, n: int, weight: float = 1.0) -> Topology:
        """Every UAV hears every other: n (n − 1) edges."""
        n = _count(n)
        i = np.repeat(np.arange(n, dtype=np.int64), n - 1)
        # Row i lists 0 … n−1 without i: j = k + (k >= i) for k = 0 … n−2.
        k = np.tile(np.arange(n - 1, dtype=np.int64), n)
        return cls._from_arrays(n, k + (k >= i), i, weight)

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
    def source_components(self) -> list[list[int]]:
        """The groups of UAVs that hear nobody outside themselves (strongly connected
        components without an in-link from outside), each sorted, in order of their smallest
        UAV. The graph has a directed spanning tree iff there is exactly one."""
        return [[int(u) for u in g] for g in self._core.source_components()]

    def reached_from(self, sources: Sequence[int]) -> list[int]:
        """The UAVs that hear one of ``sources``, directly or through others (edge j → i),
        and the sources themselves, sorted."""
        return [int(u) for u in self._core.reached_from([int(s) for s in sources])]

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
