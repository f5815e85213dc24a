"""Cholesky factorisation of a small symmetric positive definite block in band storage.

The step solve (step_compliance) factorises blocks of the catenary's step matrix S on
patches of a few hundred to a thousand DOFs, many times per run. Ordered along the line,
such a block has a narrow band (a node couples only with its neighbours along the wires
and across the droppers: bandwidth ~16), and LAPACK's band Cholesky (dpbtrf, dpbtrs)
factorises and solves it in a tenth of the time SuperLU takes, whose set-up costs more
than the arithmetic at this size (notes/performance.md).

Example
-------
>>> import numpy as np, scipy.sparse as sp
>>> A = sp.diags([-1.0, 4.0, -1.0], [-1, 0, 1], shape=(5, 5)).tocsr()
>>> f = BandCholesky.of_block(A, np.arange(5), np.arange(5))
>>> x = f.solve(np.ones((5, 1)))
>>> bool(np.allclose(A @ x, 1.0))
True
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from numba import njit
from scipy.linalg.lapack import dpbtrf, dpbtrs

MAX_BANDWIDTH = 200  # beyond this the band holds more than a sparse LU would: not used


class NotBanded(ValueError):
    """The block is not narrow-banded in the given order, or not positive definite."""


class BandCholesky:
    """L L^T of the block A[rows][:, rows] of a CSR matrix, the rows taken in `order`.

    `solve(B)` takes and returns arrays in the rows' own order (rows as given)."""

    def __init__(self, factor: np.ndarray, order: np.ndarray):
        self.factor, self.order = factor, order

    @classmethod
    def of_block(cls, A: sp.csr_matrix, rows: np.ndarray, order: np.ndarray) -> "BandCholesky":
        """Factorise A[rows][:, rows] (symmetric positive definite; its lower triangle is
        read) with the rows permuted by `order` (a permutation of range(len(rows)) that
        puts them along the line). Raises NotBanded if the band would be wider than
        MAX_BANDWIDTH or the block is not positive definite."""
        at = np.full(A.shape[0], -1, np.int64)
        at[rows[order]] = np.arange(len(rows))
        kd = _lower_bandwidth(A.indptr, A.indices, rows[order], at)
        if kd > MAX_BANDWIDTH:
            raise NotBanded(f"bandwidth {kd} > {MAX_BANDWIDTH}")
        band = _lower_band(A.indptr, A.indices, A.data, rows[order], at, kd)
        factor, info = dpbtrf(band, lower=1, overwrite_ab=1)
        if info != 0:
            raise NotBanded(f"dpbtrf info {info}: not positive definite")
        return cls(factor, order)

    def solve(self, B: np.ndarray) -> np.ndarray:
        """X with A X = B (B: (n, k), in the rows' own order)."""
        x, info = dpbtrs(self.factor, B[self.order], lower=1)
        if info != 0:
            raise ValueError(f"dpbtrs info {info}")
        X = np.empty_like(x)
        X[self.order] = x
        return X


@njit(cache=True)
def _lower_bandwidth(indptr, indices, rows, at):
    """max(i - j) over the block's entries (i, j) at band positions i = at[row], j = at[col]."""
    kd = 0
    for i in range(len(rows)):
        r = rows[i]
        for k in range(indptr[r], indptr[r + 1]):
            j = at[indices[k]]
            if j >= 0 and i - j > kd:
                kd = i - j
    return kd


@njit(cache=True)
def _lower_band(indptr, indices, data, rows, at, kd):
    """LAPACK's lower band storage ab[i - j, j] = A[i, j] (i >= j) of the block."""
    ab = np.zeros((kd + 1, len(rows)))
    for i in range(len(rows)):
        r = rows[i]
        for k in range(indptr[r], indptr[r + 1]):
            j = at[indices[k]]
            if 0 <= j <= i:
                ab[i - j, j] += data[k]
    return ab
