"""The catenary in the Exudyn system: one ObjectGenericODE2 over generic nodes.

The catenary's finite-element DOFs (6 per FE node: 3 translations, 3 rotations) that
are free in the state become Exudyn ODE2 coordinates, grouped `node_group` FE nodes per
Exudyn NodeGenericODE2 (Exudyn gathers each node's coordinates in every residual, and a
coordinate load costs in proportion to its node's size: 4 is the measured optimum).
Their order is the state's free-DOF order, so they come first in Exudyn's ODE2 vector.

Frames: the coordinates are in nodal frames (catenary.frames): each wire node's
translations and rotations are along its wire's own axes (x along the wire, z up at a
dropper, clamp or steady-arm node), not the global ones. :meth:`CatenaryPart.locate`
returns, for a wire at an arc length, the Exudyn node, coordinate and marker of a DOF
in global terms, which is what a user's sensor or load needs.

Fixed DOFs (supports, and outside a moving window the DOFs held static) are not
coordinates: they stay at the state's displacement. The steady arms' records (the
contact wire's vertical displacement at each arm) are read here too.
"""
from __future__ import annotations

from dataclasses import dataclass

import exudyn as exu
import numpy as np
from exudyn.utilities import ObjectGenericODE2
from numba import njit

from ..catenary.frames import ModelCatenary
from ..catenary.mesh import CW, MW
from ..catenary.statics import StaticState
from .part import Part


def sparse_container(csr) -> exu.MatrixContainer:
    """An Exudyn MatrixContainer holding the sparse matrix `csr`."""
    mc = exu.MatrixContainer()
    mc.SetWithSparseMatrix(csr.tocsr())
    return mc


@dataclass(frozen=True)
class WireCoordinate:
    """Where a catenary DOF lives in the Exudyn system (CatenaryPart.locate).

    fe_node: the FE node (mesh numbering); s_m: its track position [m]; dof: its mesh DOF
    (6 fe_node + direction, 0-2 translations, 3-5 rotations, in the node's own frame);
    node: the Exudyn node number; coordinate: the coordinate inside that node; index:
    the ODE2 index in Exudyn's system vector (-1 when located before the model is
    assembled, as in an on_build hook: CatenaryPart.gidx[dof] after it); marker: an
    Exudyn NodeCoordinate marker on it; axis (3,): the global direction of the
    coordinate's axis (a value x of the coordinate moves the node by x * axis)."""

    fe_node: int
    s_m: float
    dof: int
    node: int
    coordinate: int
    index: int
    marker: int
    axis: np.ndarray


class CatenaryPart(Part):
    """The catenary's Exudyn nodes and object, and the map from mesh DOFs to coordinates.

    `nodes` (Exudyn node numbers), `object` (the ObjectGenericODE2), `node_of` (each FE
    node's position in `nodes`, -1: none), `local` (each mesh DOF's coordinate inside its
    Exudyn node, -1: fixed) after add_to; `gidx` (each mesh DOF's ODE2 index, -1: fixed),
    `n` (the catenary's coordinates: the first n of the system) after index."""

    def __init__(self, state: StaticState, model_catenary: ModelCatenary, u0: np.ndarray, v0: np.ndarray | None,
                 node_group: int):
        """u0, v0 (n_dofs,): the start displacement and velocity (mesh numbering, global
        axes; v0 None: at rest)."""
        self.state, self.model_catenary, self.node_group = state, model_catenary, int(node_group)
        self.u0, self.v0 = u0, v0
        self.mbs = None
        self._markers: dict[int, int] = {}  # mesh DOF -> its NodeCoordinate marker

    def add_to(self, mbs) -> None:
        """One Exudyn node per node_group consecutive FE nodes with free DOFs, and the
        GenericODE2 with the sparse M, K, C and the constant load f0."""
        model_catenary = self.model_catenary
        free = model_catenary.free
        self.mbs = mbs
        counts = np.bincount(free // 6, minlength=self.state.mesh.n_nodes)
        u0 = model_catenary.frames.to_nodal(self.u0)[free]
        v0 = model_catenary.frames.to_nodal(self.v0)[free] if self.v0 is not None else np.zeros(len(free))
        fe_nodes = np.flatnonzero(counts)
        group = np.arange(len(fe_nodes)) // self.node_group
        sizes = np.bincount(group, weights=counts[fe_nodes]).astype(int)  # coordinates per Exudyn node
        self.node_of = np.full(self.state.mesh.n_nodes, -1)
        self.node_of[fe_nodes] = group
        self.nodes = []
        start = 0
        # Exudyn items as plain dicts (what NodeGenericODE2(...) turns into): the item classes
        # cost as much again in Python per item
        for c in sizes.tolist():
            self.nodes.append(mbs.AddNode({
                "nodeType": "GenericODE2", "numberOfODE2Coordinates": c, "referenceCoordinates": [0.0] * c,
                "initialCoordinates": u0[start:start + c].tolist(), "initialCoordinates_t": v0[start:start + c].tolist()}))
            start += c
        self.local = np.full(model_catenary.n_dofs, -1)
        self.local[free] = np.arange(len(free)) - np.repeat(np.cumsum(sizes) - sizes, sizes)
        n = len(free)

        def jacobian(mbs, t, itemNumber, q, q_t, fODE2, fODE2_t):
            jac = exu.MatrixContainer()
            jac.Initialize(n, n, False)  # empty: Exudyn adds K and C itself (no dense numerics)
            return jac

        self.object = mbs.AddObject(ObjectGenericODE2(
            nodeNumbers=self.nodes, massMatrix=sparse_container(model_catenary.M), stiffnessMatrix=sparse_container(model_catenary.K),
            dampingMatrix=sparse_container(model_catenary.C), forceVector=model_catenary.f0.tolist(), jacobianUserFunction=jacobian))

    def marker(self, dof: int) -> int:
        """A NodeCoordinate marker on mesh DOF `dof` (which must be free): one per DOF,
        shared by every part that asks (each pantograph's contact)."""
        markers = self._markers
        if dof not in markers:
            node = self.nodes[self.node_of[dof // 6]]
            markers[dof] = self.mbs.AddMarker({"markerType": "NodeCoordinate", "nodeNumber": node,
                                               "coordinate": int(self.local[dof])})
        return markers[dof]

    def index(self, mbs) -> None:
        """The ODE2 index of every mesh DOF, after Assemble; the steady arms' coordinates."""
        st = self.state
        start = np.array([mbs.GetNodeODE2Index(nd) for nd in self.nodes])
        node = self.node_of[np.arange(st.mesh.n_dofs) // 6]
        self.gidx = np.where(self.local >= 0, start[np.maximum(node, 0)] + self.local, -1)
        self.n = len(st.free)
        if not np.array_equal(self.gidx[st.free], np.arange(self.n)):
            raise AssertionError("the catenary's coordinates are expected first, in free-DOF order")
        arm_nodes = np.array([a.cw_node for a in st.mesh.arms], int)
        self.arm_gidx = self.gidx[6 * arm_nodes + 2]
        self.arm_static = st.u[6 * arm_nodes + 2]
        self.arm_s_m = st.layout.pole_s_m[[a.pole for a in st.mesh.arms]]

    def arm_uplift(self, q: np.ndarray) -> tuple[np.ndarray, float]:
        """Each steady arm's contact-wire uplift [m] from static (0 where the model does
        not have the DOF) and the largest |uplift| (NaN if one is not finite)."""
        return _arm_uplift(q, self.arm_gidx, self.arm_static)

    def in_mesh(self, x: np.ndarray, held: np.ndarray) -> np.ndarray:
        """A catenary vector (n_dofs,) in mesh numbering and global axes from Exudyn's
        coordinates x (nodal frames), the fixed DOFs at `held` (nodal frames)."""
        full = held.copy()
        full[self.state.free] = x[:self.n]
        return self.model_catenary.frames.to_global(full)

    def handover(self, q, v, a) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Displacement, velocity and acceleration (n_dofs,) in mesh numbering, global axes
        (a DOF the model does not have: static, at rest)."""
        zero = np.zeros_like(self.model_catenary.u)
        return self.in_mesh(q, self.model_catenary.u), self.in_mesh(v, zero), self.in_mesh(a, zero)

    def initial_accelerations(self, a_mesh: np.ndarray) -> np.ndarray:
        """Exudyn's first n accelerations from a (n_dofs,) in mesh numbering, global axes."""
        return self.model_catenary.frames.to_nodal(a_mesh)[self.model_catenary.free]

    def locate(self, s_m: float, wire: str = "contact", direction: int | str = "z",
               section: int = 0) -> WireCoordinate:
        """The coordinate of the `wire` ("contact" or "messenger") of section `section` at
        the FE node nearest track position s_m [m]: direction "x", "y" or "z" the global
        translation (the node's own axis closest to it: a key node's z is exactly the
        vertical, the others' within the wire's slope), or 0-5 in the node's own frame
        (0-2 translations, 3-5 rotations). A marker on it is made (so call this before
        Assemble when a sensor or load will use it; the index is known after it).

        Raises ValueError if that node's DOF is not a coordinate of this model (a support,
        or outside a moving window)."""
        mesh = self.state.mesh
        if wire not in ("contact", "messenger"):
            raise ValueError(f"wire {wire!r}; allowed: 'contact', 'messenger'")
        kind = CW if wire == "contact" else MW
        chains = [c for c in mesh.chains if c.kind == kind]
        if not 0 <= section < len(chains):
            raise ValueError(f"section {section}: the {wire} wire has sections 0..{len(chains) - 1}")
        nodes = np.asarray(chains[section].nodes)
        fe = int(nodes[np.argmin(np.abs(mesh.node_s_m[nodes] - s_m))])
        if isinstance(direction, str):
            if direction not in ("x", "y", "z"):
                raise ValueError(f"direction {direction!r}; allowed: 'x', 'y', 'z' or 0-5")
            direction = int(np.argmax(np.abs(self.model_catenary.frames.R[fe][:, "xyz".index(direction)])))
        dof = 6 * fe + int(direction)
        if self.local[dof] < 0:
            raise ValueError(f"the {wire} wire's DOF {direction} at s = {mesh.node_s_m[fe]:.2f} m is held "
                             f"(a support, or outside the catenary window): no coordinate to sense")
        index = int(self.gidx[dof]) if hasattr(self, "gidx") else -1
        axis = self.model_catenary.frames.R[fe][direction % 3]
        return WireCoordinate(fe, float(mesh.node_s_m[fe]), dof, int(self.nodes[self.node_of[fe]]),
                              int(self.local[dof]), index, int(self.marker(dof)), np.array(axis, float))


@njit(cache=True)
def _arm_uplift(q, idx, static):
    """CatenaryPart.arm_uplift's arithmetic."""
    arm = np.zeros(len(idx))
    largest = 0.0
    for i in range(len(idx)):
        if idx[i] >= 0:
            arm[i] = q[idx[i]] - static[i]
        x = abs(arm[i])
        if not np.isfinite(x):
            largest = np.nan
        elif x > largest:
            largest = x
    return arm, largest
