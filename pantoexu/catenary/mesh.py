"""The catenary mesh: nodes, elements by kind, node sets and the DOF map (method.md 4).

Every wire node has 6 DOFs (3 translations, 3 rotations), numbered node-major:
DOF 6*k + j for node k, j = 0..5 (ux, uy, uz, rx, ry, rz). Droppers and steady arms
are pin-ended bars that share only the translations of the wire nodes they hang from;
a steady arm's hinge and a messenger support's ground end are fixed points, not nodes.

Each section has one contact wire (CW) and one messenger wire (MW), each a polyline
through its own support points and dropper points (in an overlap two sections' wires
run side by side through the same poles), with `elements_between_droppers`
beam elements between consecutive key points.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..case import Case, Wire
from ..layout import Layout

CW, MW, SW = 0, 1, 2  # contact wire, messenger, stitch wire (catenary.stitch)


@dataclass(frozen=True)
class WireChain:
    """One wire of one section: its nodes in order along the line."""

    section: int
    kind: int  # CW, MW or SW
    nodes: np.ndarray  # (n,) node indices in travel order
    key_nodes: np.ndarray  # (k,) node indices of supports and dropper points, in order
    first_pole: int
    last_pole: int


@dataclass(frozen=True)
class SteadyArmSite:
    pole: int
    section: int
    cw_node: int
    mw_node: int


@dataclass(frozen=True)
class Mesh:
    xyz: np.ndarray  # (N, 3) reference node positions [m]
    node_s_m: np.ndarray  # (N,) track arc length of each node (interpolated between key points)
    beam_nodes: np.ndarray  # (B, 2)
    beam_kind: np.ndarray  # (B,) CW, MW or SW
    dropper_nodes: np.ndarray  # (D, 2) [CW node, the MW (or stitch wire) node it hangs from]
    dropper_layout: np.ndarray  # (D,) index into the layout's droppers
    lumped_nodes: np.ndarray  # (L,) clamp masses
    lumped_kg: np.ndarray  # (L,)
    chains: tuple[WireChain, ...]
    arms: tuple[SteadyArmSite, ...]
    anchors: np.ndarray  # (A,) nodes pinned at the section ends
    anchor_torsion_dof: np.ndarray  # (A,) the rotation DOF (0..2) fixed to stop the twist mode
    # stiff ties between DOFs of coincident nodes (a stitch wire's pinned clamps on the
    # messenger, catenary.stitch): DOF pairs (P, 2) and their stiffness (P,) [N/m, N m/rad]
    links: np.ndarray = field(default_factory=lambda: np.zeros((0, 2), int))
    link_stiffness: np.ndarray = field(default_factory=lambda: np.zeros(0))

    @property
    def n_nodes(self) -> int:
        return len(self.xyz)

    @property
    def n_dofs(self) -> int:
        return 6 * len(self.xyz)

    def cw_chains(self) -> list[WireChain]:
        return [c for c in self.chains if c.kind == CW]


def polyline(key: np.ndarray, n_sub: int) -> np.ndarray:
    """Points subdividing each interval of `key` (k, d) into n_sub equal parts."""
    f = np.arange(n_sub) / n_sub
    pts = key[:-1, None, :] + f[None, :, None] * (key[1:] - key[:-1])[:, None, :]
    return np.vstack([pts.reshape(-1, key.shape[1]), key[-1:]])


def build_mesh(case: Case, layout: Layout) -> Mesh:
    """Mesh the layout: CW and MW per section, droppers, clamps, steady-arm sites."""
    n_sub = case.catenary.elements_between_droppers
    drop = case.catenary.droppers
    xyz, node_s, beams, kinds, chains, arms, anchors = [], [], [], [], [], [], []
    d_nodes, d_layout, lumped_n, lumped_m = [], [], [], []
    n = 0
    for si, sec in enumerate(layout.sections):
        poles = range(sec.first_pole, sec.last_pole + 1)
        span_drops = [layout.span_droppers(k, si) for k in range(sec.first_pole, sec.last_pole)]
        drops = np.concatenate(span_drops)
        key_nodes = {}
        for kind, sup, dpt in ((CW, sec.r_cw, layout.d_cw), (MW, sec.r_mw, layout.d_mw)):
            key, key_s = [], []
            for i, k in enumerate(range(sec.first_pole, sec.last_pole)):
                key += [sup[i:i + 1], dpt[span_drops[i]]]
                key_s += [layout.pole_s_m[k:k + 1], layout.dropper_s_m[span_drops[i]]]
            key.append(sup[-1:])
            key_s.append(layout.pole_s_m[sec.last_pole:sec.last_pole + 1])
            pts = polyline(np.vstack(key), n_sub)
            idx = n + np.arange(len(pts))
            xyz.append(pts)
            node_s.append(polyline(np.concatenate(key_s)[:, None], n_sub)[:, 0])
            beams.append(np.stack([idx[:-1], idx[1:]], axis=1))
            kinds.append(np.full(len(pts) - 1, kind))
            key_idx = idx[::n_sub]
            key_nodes[kind] = key_idx
            chains.append(WireChain(si, kind, idx, key_idx, sec.first_pole, sec.last_pole))
            anchors += [idx[0], idx[-1]]
            n += len(pts)
        # key points alternate: pole, its span's droppers, next pole, ...
        is_drop = np.concatenate([np.r_[False, np.ones(len(d), bool)] for d in span_drops] + [[False]])
        for kind in (CW, MW):
            ki = key_nodes[kind]
            key_nodes[(kind, "drop")] = ki[is_drop]
            key_nodes[(kind, "pole")] = ki[~is_drop]
        d_nodes.append(np.stack([key_nodes[(CW, "drop")], key_nodes[(MW, "drop")]], axis=1))
        d_layout.append(drops)
        lumped_n += [key_nodes[(CW, "drop")], key_nodes[(MW, "drop")]]
        lumped_m += [np.full(len(drops), drop.cw_clamp_kg), np.full(len(drops), drop.mw_clamp_kg)]
        cw_p, mw_p = key_nodes[(CW, "pole")], key_nodes[(MW, "pole")]
        for j, p in enumerate(poles):
            if sec.first_pole < p < sec.last_pole:
                arms.append(SteadyArmSite(p, si, int(cw_p[j]), int(mw_p[j])))
                lumped_n.append(np.array([cw_p[j]]))
                lumped_m.append(np.array([case.catenary.steady_arm.clamp_kg]))
    xyz = np.vstack(xyz)
    anchors = np.array(anchors)
    # the twist mode is held by the rotation about the global axis closest to the wire
    beam_nodes = np.vstack(beams)
    tangent = np.zeros((len(xyz), 3))
    np.add.at(tangent, beam_nodes[:, 0], xyz[beam_nodes[:, 1]] - xyz[beam_nodes[:, 0]])
    np.add.at(tangent, beam_nodes[:, 1], xyz[beam_nodes[:, 1]] - xyz[beam_nodes[:, 0]])
    torsion = np.argmax(np.abs(tangent[anchors]), axis=1)
    keep = np.concatenate(lumped_m) > 0
    return Mesh(xyz, np.concatenate(node_s), beam_nodes, np.concatenate(kinds), np.vstack(d_nodes), np.concatenate(d_layout),
                np.concatenate(lumped_n)[keep], np.concatenate(lumped_m)[keep], tuple(chains), tuple(arms),
                anchors, torsion)


def horizontal_tangent(mesh: Mesh, nodes: np.ndarray) -> np.ndarray:
    """The horizontal unit direction (k, 3) of each node's wire at the node (interior
    nodes of a chain: from the node before to the node after, whose indices are
    consecutive)."""
    nodes = np.asarray(nodes, int)
    a = mesh.xyz[nodes + 1] - mesh.xyz[nodes - 1]
    a[:, 2] = 0.0
    return a / np.linalg.norm(a, axis=1)[:, None]


def wire_of(case: Case, kind: int) -> Wire:
    """The section data of a wire kind (a stitch wire's: the messenger's where the case has none)."""
    cat = case.catenary
    if kind == SW and cat.stitch is not None:
        return cat.stitch.wire
    return cat.contact_wire if kind == CW else cat.messenger_wire
