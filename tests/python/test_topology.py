"""Topology: the direction convention from edge lists, adjacency and networkx."""

from __future__ import annotations

import networkx as nx
import numpy as np
import pytest
import uavform


def test_edge_convention_i_hears_j() -> None:
    t = uavform.Topology.from_edges(3, [(0, 1), (1, 2)], weight=0.5)  # 1 hears 0, 2 hears 1
    a = t.adjacency
    assert a[1, 0] == 0.5 and a[2, 1] == 0.5 and a[0, 1] == 0.0
    np.testing.assert_array_equal(t.laplacian, np.diag(a.sum(axis=1)) - a)
    assert t.spanning_tree_roots() == [0]
    assert t.n == 3


def test_networkx_round_trip_keeps_direction() -> None:
    g = nx.DiGraph()
    g.add_nodes_from(range(4))
    g.add_edge(0, 1, weight=2.0)  # information flows 0 -> 1: UAV 1 hears UAV 0
    g.add_edge(1, 2, weight=1.0)
    g.add_edge(3, 2, weight=0.5)
    t = uavform.Topology.from_networkx(g)
    assert t.adjacency[1, 0] == 2.0 and t.adjacency[2, 3] == 0.5
    assert t == uavform.Topology.from_edges(4, [(0, 1, 2.0), (1, 2, 1.0), (3, 2, 0.5)])
    back = t.to_networkx()
    assert set(back.edges) == set(g.edges)
    assert back[0][1]["weight"] == 2.0
    assert not t.has_spanning_tree()  # 0 and 3 are both sources


def test_adjacency_round_trip_and_scaling() -> None:
    a = np.array([[0, 0.02, 0], [0.02, 0, 0.01], [0, 0.03, 0]])
    t = uavform.Topology.from_adjacency(a)
    np.testing.assert_array_equal(t.adjacency, a)
    np.testing.assert_allclose(t.scaled(3.0).adjacency, 3 * a)


@pytest.mark.parametrize("seed", range(30))
def test_spanning_tree_roots_match_networkx_reachability(seed: int) -> None:
    rng = np.random.default_rng(seed)
    n = int(rng.integers(2, 12))
    mask = rng.random((n, n)) < rng.uniform(0.05, 0.4)
    np.fill_diagonal(mask, False)
    t = uavform.Topology.from_adjacency(mask.astype(float))
    g = t.to_networkx()
    expected = [r for r in range(n) if len(nx.descendants(g, r)) == n - 1]
    assert t.spanning_tree_roots() == expected
    assert t.has_spanning_tree() == bool(expected)


@pytest.mark.parametrize(
    ("edges", "match"),
    [
        ([(1, 1)], "self-loop"),
        ([(0, 5)], "outside"),
        ([(-1, 0)], "outside"),
        ([(0, 1, -0.5)], "weight"),
        ([(0, 1, float("nan"))], "weight"),
        ([(0, 1), (0, 1)], "twice"),
        ([(0, 1.5)], "integer"),
    ],
)
def test_bad_edges(edges, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        uavform.Topology.from_edges(3, edges)


def test_bad_adjacency_names_entry() -> None:
    with pytest.raises(ValueError, match=r"a\[1\]\[0\]"):
        uavform.Topology.from_adjacency([[0, 0], [-1, 0]])
    with pytest.raises(ValueError, match=r"a\[1\]\[1\]"):
        uavform.Topology.from_adjacency([[0, 0], [0, 1]])
    with pytest.raises(ValueError, match="square"):
        uavform.Topology.from_adjacency(np.zeros((2, 3)))
