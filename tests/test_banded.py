"""The band Cholesky of a sparse SPD block (pantoexu/banded.py)."""
import numpy as np
import pytest
import scipy.sparse as sp
from scipy.sparse.linalg import spsolve

from pantoexu.banded import MAX_BANDWIDTH, BandCholesky, NotBanded


def _chain(n: int, width: int, seed: int = 0) -> sp.csr_matrix:
    """A random SPD matrix with lower bandwidth `width` (diagonally dominant)."""
    rng = np.random.default_rng(seed)
    A = sp.tril(sp.random(n, n, density=0.3, random_state=seed), 0)
    A = sp.triu(A, -width)
    A = (A + A.T).tocsr()
    return (A + sp.diags(np.abs(A).sum(axis=1).A1 + 1.0 + rng.random(n))).tocsr()


def test_a_block_taken_in_any_order_solves_like_a_sparse_lu():
    """The block A[rows][:, rows] of a matrix whose rows are scrambled, factorised in the
    order that makes it banded again, solves as scipy's sparse LU does."""
    n, width = 300, 7
    B = _chain(n, width)
    perm = np.random.default_rng(1).permutation(n)  # A[perm][:, perm] = B
    A = B[np.argsort(perm)][:, np.argsort(perm)].tocsr()
    assert np.allclose(A[perm][:, perm].toarray(), B.toarray())
    rows = np.sort(perm[50:250])  # a block of A: B's rows 50..249, in A's numbering
    order = np.argsort(np.argsort(perm)[rows])  # along B's band
    f = BandCholesky.of_block(A, rows, order)
    assert f.factor.shape[0] - 1 <= width
    rhs = np.random.default_rng(2).standard_normal((len(rows), 3))
    x = f.solve(rhs)
    ref = np.column_stack([spsolve(A[rows][:, rows].tocsc(), rhs[:, k]) for k in range(3)])
    assert np.abs(x - ref).max() < 1e-12 * np.abs(ref).max()


def test_a_wide_or_indefinite_block_is_refused():
    A = _chain(3 * MAX_BANDWIDTH, 3)
    rows = np.arange(A.shape[0])
    scrambled = np.random.default_rng(3).permutation(len(rows))
    with pytest.raises(NotBanded, match="bandwidth"):
        BandCholesky.of_block(A, rows, scrambled)
    with pytest.raises(NotBanded, match="not positive definite"):
        BandCholesky.of_block((-A).tocsr(), rows, rows)
