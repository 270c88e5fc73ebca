"""The large eigenproblems of the stability analysis, solved by LAPACK (docs/stability.md):
the C++ core hands over a strongly connected component's Laplacian block when it is too large
for Eigen — a nonsymmetric one with its structural zero deflated, a symmetric one of 256 UAVs
or more whole (its zero, the eigenvalue of least magnitude, is dropped by the core).

A symmetric block (an undirected graph) whose nonzeros lie in a narrow band once its rows are
put in reverse Cuthill–McKee order — a ring, a lattice, a chain of neighbourhoods — is solved
as a band matrix (LAPACK's symmetric band eigensolver through ``scipy.linalg.eigvals_banded``):
O(n b²) work for half-bandwidth b instead of O(n³), with the same accuracy as the dense
solver (the permutation is exact, the band holds every nonzero). Every other block goes to
numpy's dense solvers.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

#: The band path is taken when the half-bandwidth is at most this fraction of the order:
#: beyond it the band solver's O(n b²) is no longer far below the dense solver's O(n³).
BAND_FRACTION = 0.05


def eigenvalues(a: NDArray[np.float64], symmetric: bool) -> NDArray[np.complex128]:
    """The eigenvalues of the square ``a`` (ascending for a symmetric one)."""
    a = np.asarray(a, dtype=np.float64)
    if not symmetric:
        return np.asarray(np.linalg.eigvals(a), dtype=np.complex128)
    n = a.shape[0]
    if n >= 256:
        from scipy.linalg import eigvals_banded
        from scipy.sparse import csr_matrix
        from scipy.sparse.csgraph import reverse_cuthill_mckee

        i, j = np.nonzero(a)
        values = a[i, j]
        order = reverse_cuthill_mckee(csr_matrix((values, (i, j)), shape=(n, n)), True)
        rank = np.empty(n, dtype=np.intp)
        rank[order] = np.arange(n)  # the row's place in the new order
        pi, pj = rank[i], rank[j]
        b = int(np.max(np.abs(pi - pj))) if i.size else 0
        if b <= BAND_FRACTION * n:
            # Lower band storage of the reordered matrix: band[r − c, c] = a'[r, c], r >= c.
            lower = pi >= pj
            band = np.zeros((b + 1, n))
            band[pi[lower] - pj[lower], pj[lower]] = values[lower]
            w = eigvals_banded(band, lower=True)
            return np.asarray(np.sort(w), dtype=np.complex128)
    return np.asarray(np.linalg.eigvalsh(a), dtype=np.complex128)


__all__ = ["BAND_FRACTION", "eigenvalues"]
