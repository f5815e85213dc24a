"""Nodal frames: each wire node's DOFs along its own wire instead of the global axes.

A beam element's matrices are sparse in its own axes (axial, two bending planes,
torsion: 40 of 144 entries) and dense once rotated to the global axes, because a
sagged, staggered wire is never quite parallel to x. Between two key points (supports,
dropper points) the mesh is a straight polyline (mesh._polyline), so every node inside
such an interval can take the axes of its elements as its own: in those coordinates
its elements' matrices are the local ones. A key node takes the plan direction of the
element that starts there (turned about the vertical only), so that its vertical
displacement stays a coordinate: droppers, steady arms and everything that reads a key
node's vertical displacement see the same coordinate as before. Anchors (the wires'
ends, with one rotation fixed about a global axis) keep the global axes.

This is an exact, orthogonal change of coordinates: x_nodal = T x_global with T
block-diagonal (one rotation per node, for its 3 displacements and its 3 rotations),
A_nodal = T A T^T for a matrix. On the 22-span line it takes M, K and C from ~230 000
to ~85 000 non-zeros each and the LU of the step matrix from ~660 000 to ~330 000
(notes/performance.md).

Example
-------
>>> import numpy as np
>>> R = np.tile(np.eye(3), (2, 1, 1)); R[1] = [[0, 1, 0], [-1, 0, 0], [0, 0, 1]]
>>> fr = NodalFrames(R)
>>> x = np.arange(12.0)
>>> bool(np.allclose(fr.to_global(fr.to_nodal(x)), x)), fr.to_nodal(x)[6:9].tolist()
(True, [7.0, -6.0, 8.0])
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from numba import njit

from .assemble import prune
from .beam import local_axes
from .mesh import Mesh
from .statics import StaticState


@dataclass(frozen=True)
class NodalFrames:
    """R (N, 3, 3): node k's axes as the rows of R[k] (global components), for both its
    displacements and its rotations; identity where a node keeps the global axes."""

    R: np.ndarray

    @property
    def T(self) -> sp.csr_matrix:
        """x_nodal = T x_global, (6N, 6N), orthogonal."""
        blocks = np.repeat(self.R, 2, axis=0)  # (2N, 3, 3): displacements, rotations
        rows, cols = _block_entries(np.arange(len(blocks)))
        n = 3 * len(blocks)
        return sp.csr_matrix((blocks.ravel(), (rows, cols)), shape=(n, n))

    def rotated(self) -> np.ndarray:
        """Indices of the nodes whose frame is not the global one."""
        return np.flatnonzero(np.abs(self.R - np.eye(3)).max(axis=(1, 2)) > 0.0)

    def to_nodal(self, x: np.ndarray) -> np.ndarray:
        """A mesh-numbered vector (6N,) of displacements/rotations or forces/moments in nodal axes."""
        return np.einsum("kij,kbj->kbi", self.R, x.reshape(-1, 2, 3)).ravel()

    def to_global(self, x: np.ndarray) -> np.ndarray:
        """The inverse of to_nodal: a mesh-numbered vector in nodal axes back in global axes."""
        return np.einsum("kji,kbj->kbi", self.R, x.reshape(-1, 2, 3)).ravel()

    def blocks(self, nodes: np.ndarray) -> np.ndarray:
        """(len(nodes), 6, 6) block-diagonal rotations diag(R, R) of the nodes: global -> nodal."""
        out = np.zeros((len(nodes), 6, 6))
        out[:, :3, :3] = out[:, 3:, 3:] = self.R[nodes]
        return out


def element_to_nodal(blocks: np.ndarray, x: np.ndarray) -> np.ndarray:
    """x (12,) or (12, k) on an element's two nodes (6 per node, global axes) in the
    nodes' own axes; blocks (2, 6, 6): NodalFrames.blocks of the two nodes."""
    return (blocks @ x.reshape(2, 6, -1)).reshape(x.shape)


def nodal_frames(mesh: Mesh) -> NodalFrames:
    """The frames of a mesh: nodes inside a key-point interval of a wire take their
    elements' axes (beam.local_axes); key nodes the axes of the element that starts there
    turned level (its plan direction, the horizontal normal, the vertical); anchors the
    global axes."""
    R = np.tile(np.eye(3), (mesh.n_nodes, 1, 1))
    starts = mesh.beam_nodes[:, 0]
    R_el, _ = local_axes(mesh.xyz[starts], mesh.xyz[mesh.beam_nodes[:, 1]])
    keys = np.concatenate([c.key_nodes for c in mesh.chains])
    at_key = np.isin(starts, keys)
    R[starts[~at_key]] = R_el[~at_key]
    # local_axes' y is horizontal: (x, y, x cross y) turned about y until x is level
    level = R_el[at_key].copy()
    level[:, 0, 2] = 0.0
    level[:, 0] /= np.linalg.norm(level[:, 0], axis=1)[:, None]
    level[:, 2] = [0.0, 0.0, 1.0]
    R[starts[at_key]] = level
    R[mesh.anchors] = np.eye(3)
    return NodalFrames(R)


@dataclass(frozen=True)
class ModelCatenary:
    """The catenary's equations as the monolithic model integrates them, in nodal frames.

    free (n,): the mesh DOFs that move; M, K, C (n, n) and f0 (n,): their matrices and
    constant load (fixed DOFs' contributions included, as in the static state); u
    (n_dofs,): every DOF's static displacement in mesh numbering (the fixed ones are held
    there); frames: the nodal frames all of them are in; xyz (n_dofs // 6, 3): the mesh's
    reference node positions [m] (global)."""

    free: np.ndarray
    M: sp.csr_matrix
    K: sp.csr_matrix
    C: sp.csr_matrix
    f0: np.ndarray
    u: np.ndarray
    frames: NodalFrames
    xyz: np.ndarray

    @property
    def n_dofs(self) -> int:
        return len(self.u)


def model_catenary(state: StaticState, frames: NodalFrames) -> ModelCatenary:
    """The free part of a static state's catenary in the nodal frames.

    Droppers, clamps and steady arms hang from key nodes, whose frames keep the vertical:
    the vertical DOFs the droppers' loads and the steady arms' uplift use are the same in
    both (the clamps' and droppers' masses and the messenger supports' springs are
    isotropic). A node in its own axes has all its DOFs free or all fixed, so the
    rotation maps free DOFs onto free DOFs."""
    mesh = state.mesh
    hung = np.concatenate([mesh.dropper_nodes.ravel(), mesh.lumped_nodes,
                           [a.cw_node for a in mesh.arms], [a.mw_node for a in mesh.arms]]).astype(int)
    rotated = frames.rotated()
    if np.abs(frames.R[hung, 2] - [0.0, 0.0, 1.0]).max(initial=0.0) > 0.0:
        raise ValueError("nodal frames: a dropper, clamp or steady-arm node must keep the vertical as its z axis")
    _check_whole_nodes(state, rotated)
    free = state.free
    T = frames.T[free][:, free]
    M, K, C = (prune((T @ A[free][:, free] @ T.T).tocsr()) for A in (state.M, state.K, state.C))
    return ModelCatenary(free, M, K, C, T @ state.f0[free], frames.to_nodal(state.u), frames, mesh.xyz)


def restricted_catenary(line: ModelCatenary, state: StaticState, added_damping: np.ndarray) -> ModelCatenary:
    """model_catenary(state, line.frames) from the line's, without rotating again: state is
    the same mesh with more DOFs fixed (held at state.u, their load in state.f0) and
    C = the line's C + diag(added_damping) (n_dofs,) in global axes (a catenary window's
    sponge). The rotation is block-diagonal per node, so the line's rotated M, K and C
    restricted to the free DOFs are the state's; the added damping is rotated block by
    block. The same matrices to round-off, in a fifth of the time (a window is built at
    every pole)."""
    _check_whole_nodes(state, line.frames.rotated())
    free = state.free
    at = np.searchsorted(line.free, free)
    if at.max(initial=-1) >= len(line.free) or not np.array_equal(line.free[at], free):
        raise ValueError("restricted_catenary: the state must fix a superset of the line's fixed DOFs")
    M, K, C = (_principal_block(A, at) for A in (line.M, line.K, line.C))
    # diag(d) on node k's displacements (rotations) in its frame: R_k diag(d) R_k^T
    nodes = np.unique(free[added_damping[free] != 0.0] // 6)
    if len(nodes):
        d = added_damping.reshape(-1, 2, 3)[nodes]  # (k, 2, 3)
        R = np.repeat(line.frames.R[nodes], 2, axis=0)  # (2k, 3, 3)
        blocks = np.einsum("bij,bj,bkj->bik", R, d.reshape(-1, 3), R)
        rows, cols = _block_entries(2 * np.repeat(nodes, 2) + np.tile([0, 1], len(nodes)))
        pos = np.full(len(line.u), -1)
        pos[free] = np.arange(len(free))
        added = sp.csr_matrix((blocks.ravel(), (pos[rows], pos[cols])), shape=C.shape)
        C = prune((C + added).tocsr())
    return ModelCatenary(free, M, K, C, line.frames.to_nodal(state.f0)[free], line.frames.to_nodal(state.u),
                         line.frames, line.xyz)


def _principal_block(A: sp.csr_matrix, at: np.ndarray) -> sp.csr_matrix:
    """A[at][:, at] for sorted positions `at` (the same entries as scipy's indexing, read in
    one pass over only those rows: a window is built at every pole, and slicing the whole
    line's three matrices took ~3 ms of it)."""
    indptr, indices, data = _csr_block(A.indptr, A.indices, A.data, np.asarray(at, np.int64), A.shape[1])
    return sp.csr_matrix((data, indices, indptr), shape=(len(at), len(at)))


@njit(cache=True)
def _csr_block(indptr, indices, data, at, n_cols):
    """CSR arrays of the block (at, at) of a CSR matrix with sorted column indices (at sorted)."""
    new = np.full(n_cols, -1, np.int64)
    for i in range(len(at)):
        new[at[i]] = i
    ip = np.zeros(len(at) + 1, np.int64)
    for i in range(len(at)):
        c = 0
        for k in range(indptr[at[i]], indptr[at[i] + 1]):
            if new[indices[k]] >= 0:
                c += 1
        ip[i + 1] = ip[i] + c
    ix = np.empty(ip[-1], np.int32)
    dx = np.empty(ip[-1])
    for i in range(len(at)):
        j = ip[i]
        for k in range(indptr[at[i]], indptr[at[i] + 1]):
            col = new[indices[k]]
            if col >= 0:
                ix[j] = col
                dx[j] = data[k]
                j += 1
    return ip.astype(np.int32), ix, dx


def _block_entries(b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Mesh-numbered (row, column) indices of the entries of 3 x 3 blocks on the diagonal
    at block positions b (block b: DOFs 3b..3b+2, a node's displacements or rotations),
    in the order of a (len(b), 3, 3) array of the blocks raveled."""
    base = 3 * np.asarray(b)[:, None, None]
    rows, cols = np.broadcast_arrays(base + np.arange(3)[None, :, None], base + np.arange(3)[None, None, :])
    return rows.ravel(), cols.ravel()


def _check_whole_nodes(state: StaticState, rotated: np.ndarray):
    fixed = state.fixed.reshape(-1, 6)[rotated]
    if (fixed.any(axis=1) != fixed.all(axis=1)).any():
        raise ValueError("nodal frames: a node in its own axes must have all six DOFs free or all fixed")
