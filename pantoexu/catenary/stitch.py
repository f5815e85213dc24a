"""Stitch wires (Y-wires) of a stitched catenary, in the mesh (method.md 13; the case's
[catenary.stitch]).

At each stitched support a stitch wire runs from a clamp on the messenger length_m / 2
before the support to one length_m / 2 after it, each clamp at the messenger's node
nearest that place (the wire's length is the clamps' distance, within an element of the
case's). A clamp is a pin: the stitch wire's end node sits on the messenger's and is tied
to it in the three translations and in the twist about the wire (LINK_N_PER_M,
LINK_NM_PER_RAD), its bending free (clamped in rotation to the messenger's slope, it
sagged 10 % less near its ends). Its points at the droppers within it (the span's, or its
own at catenary.stitch.dropper_positions_m, placed so by the layout) lie on the
chord between the clamps (below the messenger, whose sag rises to the support) and above
the contact wire's (the droppers vertical, as the messenger's: the model's dropper loads
are vertical), and those droppers hang from it instead of from the messenger, their
clamps' masses with them. Its beams are a third wire kind, SW, with the stitch wire's
section data and tension, its geometric stiffness T_sw K_G. So the statics (the dropper
lengths for the design shape: the stitch droppers' too), both solvers and the window
take it as they take the other wires.

Between its clamps the messenger carries T_mw - T_sw (installed so: the stitch wire's
pull and the two messengers' balance at each clamp, and the messenger's geometric
stiffness there is that of its lower tension; messenger_tension).

Not modelled: the stitch clamps' own masses (0.2-0.5 kg each).
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..case import Case, CaseError
from ..layout import Layout
from .mesh import MW, SW, Mesh, WireChain, polyline


LINK_N_PER_M = 1e8  # a clamp's translational tie: 0.035 mm under a 3.5 kN stitch wire's pull
LINK_NM_PER_RAD = 1e3  # its tie in twist, only to hold the stitch wire's free twist


def with_stitch_wires(case: Case, layout: Layout, mesh: Mesh) -> Mesh:
    """The mesh with the case's stitch wires added (module docstring); unchanged without."""
    stitch = case.catenary.stitch
    if stitch is None:
        return mesh
    n_sub = case.catenary.elements_between_droppers
    poles = set(stitch.poles) if stitch.poles is not None else {a.pole for a in mesh.arms}
    drop_s = layout.dropper_s_m[mesh.dropper_layout]
    d_nodes, lumped = mesh.dropper_nodes.copy(), mesh.lumped_nodes.copy()
    xyz, node_s, beams, chains = [mesh.xyz], [mesh.node_s_m], [mesh.beam_nodes], list(mesh.chains)
    n = mesh.n_nodes
    links, link_k = [], []
    for arm in (a for a in mesh.arms if a.pole in poles):
        mw = next(c for c in mesh.chains if c.kind == MW and c.section == arm.section)
        ns = mesh.node_s_m[mw.nodes]
        s_p = layout.pole_s_m[arm.pole]
        left = int(mw.nodes[np.argmin(np.abs(ns - (s_p - stitch.length_m / 2)))])
        right = int(mw.nodes[np.argmin(np.abs(ns - (s_p + stitch.length_m / 2)))])
        s_l, s_r = mesh.node_s_m[left], mesh.node_s_m[right]
        carried = np.flatnonzero(np.isin(d_nodes[:, 1], mw.nodes) & (drop_s > s_l) & (drop_s < s_r))
        carried = carried[np.argsort(drop_s[carried])]
        _check_carried(case, stitch, len(carried), arm.pole, s_r - s_l)
        f = (drop_s[carried] - s_l) / (s_r - s_l)
        on_chord = mesh.xyz[left] + f[:, None] * (mesh.xyz[right] - mesh.xyz[left])
        on_chord[:, :2] = mesh.xyz[d_nodes[carried, 0], :2]  # above the contact wire: vertical droppers
        key = np.vstack([mesh.xyz[left], on_chord, mesh.xyz[right]])
        pts = polyline(key, n_sub)
        idx = n + np.arange(len(pts))  # its own end nodes, pinned to the messenger's
        n += len(pts)
        xyz.append(pts)
        node_s.append(polyline(np.concatenate([[s_l], drop_s[carried], [s_r]])[:, None], n_sub)[:, 0])
        twist = int(np.argmax(np.abs(mesh.xyz[right] - mesh.xyz[left])))  # the global axis nearest the wire's
        for clamp, end in ((left, idx[0]), (right, idx[-1])):
            links += [(6 * clamp + j, 6 * end + j) for j in range(3)] + [(6 * clamp + 3 + twist, 6 * end + 3 + twist)]
            link_k += [LINK_N_PER_M] * 3 + [LINK_NM_PER_RAD]
        beams.append(np.stack([idx[:-1], idx[1:]], axis=1))
        key_idx = idx[::n_sub]
        for d, node in zip(carried, key_idx[1:-1]):
            lumped[lumped == d_nodes[d, 1]] = node  # the dropper's messenger clamp goes with it
            d_nodes[d, 1] = node
        chains.append(WireChain(arm.section, SW, idx, key_idx, arm.pole, arm.pole))
    added = np.vstack(beams[1:]) if len(beams) > 1 else np.zeros((0, 2), int)
    return replace(mesh, xyz=np.vstack(xyz), node_s_m=np.concatenate(node_s), beam_nodes=np.vstack(beams),
                   beam_kind=np.concatenate([mesh.beam_kind, np.full(len(added), SW)]), dropper_nodes=d_nodes,
                   lumped_nodes=lumped, chains=tuple(chains),
                   links=np.concatenate([mesh.links, np.array(links, int).reshape(-1, 2)]),
                   link_stiffness=np.concatenate([mesh.link_stiffness, np.array(link_k, float)]))


def _check_carried(case: Case, stitch, n_carried: int, pole: int, clamps_m: float) -> None:
    """A stitch wire with droppers of its own must carry each of them: they must lie
    between its clamps (at the messenger's nodes nearest length_m / 2 either side)."""
    at = stitch.dropper_positions_m
    if at is not None and n_carried != 2 * len(at):
        raise CaseError(case.file, "catenary.stitch.dropper_positions_m", list(at),
                        f"each less than {clamps_m / 2:.2f} m from the support, inside the stitch wire's clamps at "
                        f"pole {pole} (the messenger's nodes nearest length_m / 2): a dropper at or beyond a clamp "
                        f"would not hang from it")


def clamp_nodes(mesh: Mesh) -> list[tuple[int, int]]:
    """Each stitch wire's clamps (stitch_chains' order): the messenger nodes its first and
    last nodes are pinned to (the translational ties of Mesh.links), in that order."""
    clamp_of = {int(b) // 6: int(a) // 6 for a, b in mesh.links if a % 6 == 0}
    return [(clamp_of[int(c.nodes[0])], clamp_of[int(c.nodes[-1])]) for c in stitch_chains(mesh)]


def stitch_chains(mesh: Mesh) -> list[WireChain]:
    """The mesh's stitch wires, in the order they were added (by section, then pole)."""
    return [c for c in mesh.chains if c.kind == SW]


def messenger_tension(case: Case, mesh: Mesh, tension_N: np.ndarray) -> np.ndarray:
    """The beams' pre-stress tension (E,) [N] with the messenger's between each stitch
    wire's clamps lowered by the stitch wire's (module docstring)."""
    if not stitch_chains(mesh):
        return tension_N
    T = tension_N.copy()
    first, second = mesh.beam_nodes[:, 0], mesh.beam_nodes[:, 1]
    for clamps in clamp_nodes(mesh):
        left, right = sorted(clamps)
        between = (mesh.beam_kind == MW) & (first >= left) & (second <= right) & (second == first + 1)
        T[between] -= case.catenary.stitch.wire.tension_N
    return T
