"""What a line carries, in the finite-element model (method.md 13; the case's
catenary.point_masses, missing_droppers, wear, irregularity):

- point masses on a wire's nodes (lumped: they enter M and gravity, so the statics'
  dropper lengths and both solvers take them), a section insulator's bending stiffness
  over its length;
- worn contact wire: its beams' mass and EA scaled by the remaining area, EI and GJ by
  its square (a round section), the tension unchanged;
- broken droppers: the line designed and installed with them, then their EA zero (no
  force, no stiffness; their masses and clamps stay);
- a contact-wire height irregularity h(s) (a table, or a random profile from a PSD:
  case.line_parts.irregularity_mm): the droppers' lengths found for the design shape
  raised by h, each steady arm's cantilever mounted h higher (as_built).

Positions are along the track, s [m] (mesh.node_s).
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..case import Case, Installation
from ..case.line_parts import irregularity_mm
from ..layout import Layout
from .mesh import CW, MW, Mesh


def _chain_of(mesh: Mesh, kind: int, s: float):
    """The first wire of this kind (section order) that spans s."""
    for chain in mesh.chains:
        ns = mesh.node_s_m[chain.nodes]
        if chain.kind == kind and ns.min() - 1e-9 <= s <= ns.max() + 1e-9:
            return chain
    raise ValueError(f"no {'contact' if kind == CW else 'messenger'} wire spans s = {s:g} m")


def _part_nodes(mesh: Mesh, chain, s: float, length_m: float) -> np.ndarray:
    """The chain's nodes within the part's length around s, or the nearest one."""
    ns = mesh.node_s_m[chain.nodes]
    inside = chain.nodes[np.abs(ns - s) <= length_m / 2 + 1e-9] if length_m > 0 else chain.nodes[:0]
    return inside if len(inside) else chain.nodes[[int(np.argmin(np.abs(ns - s)))]]


def point_mass_nodes(case: Case, mesh: Mesh) -> tuple[np.ndarray, np.ndarray]:
    """The point masses as lumped masses: nodes (k,) and kg (k,)."""
    nodes, kg = [], []
    for p in case.catenary.point_masses:
        at = _part_nodes(mesh, _chain_of(mesh, CW if p.wire == "contact" else MW, p.s_m), p.s_m, p.length_m)
        nodes.append(at)
        kg.append(np.full(len(at), p.mass_kg / len(at)))
    if not nodes:
        return np.zeros(0, int), np.zeros(0)
    return np.concatenate(nodes), np.concatenate(kg)


def with_line_parts(case: Case, mesh: Mesh, props: tuple[np.ndarray, ...]) -> tuple[np.ndarray, ...]:
    """The beams' section data (EA, EI, GJ, rho_A, rho_Ip, r2, T; each (E,)) with the worn
    stretches and the insulators' bending stiffness."""
    cat = case.catenary
    if not (cat.wear or any(p.EI_Nm2 is not None for p in cat.point_masses)):
        return props
    EA, EI, GJ, rhoA, rhoIp, r2, T = (x.copy() for x in props)
    beam_s = mesh.node_s_m[mesh.beam_nodes].mean(axis=1)
    for w in cat.wear:
        worn = (mesh.beam_kind == CW) & (beam_s >= w.from_m) & (beam_s < w.to_m)
        a = w.remaining_area
        EA[worn] *= a
        rhoA[worn] *= a
        rhoIp[worn] *= a * a  # rho I_p = rho A r^2 / 2, r^2 scaling with A
        r2[worn] *= a
        EI[worn] *= a * a
        GJ[worn] *= a * a
    for p in cat.point_masses:
        if p.EI_Nm2 is None:
            continue
        chain = _chain_of(mesh, CW if p.wire == "contact" else MW, p.s_m)
        on_chain = np.isin(mesh.beam_nodes[:, 0], chain.nodes) & np.isin(mesh.beam_nodes[:, 1], chain.nodes)
        EI[on_chain & (np.abs(beam_s - p.s_m) <= p.length_m / 2)] = p.EI_Nm2
    return EA, EI, GJ, rhoA, rhoIp, r2, T


def dropper_EA(case: Case, n_droppers: int):
    """Each dropper's EA [N] (D,), the missing ones' zero; the case's one value if none is."""
    EA = case.catenary.droppers.EA_N
    if not case.catenary.missing_droppers:
        return EA
    out = np.full(n_droppers, float(EA))
    out[list(case.catenary.missing_droppers)] = 0.0
    return out


def as_built(case: Case, layout: Layout, mesh: Mesh) -> tuple[Installation, np.ndarray]:
    """The installation's errors with the height irregularity h(s) added, and the contact
    wire's rise at each dropper the dropper lengths are found for [m] (D,). Each steady
    arm's cantilever is mounted h(pole) higher; the droppers are cut so that, with the
    supports pinned at their design places as the design is made, the contact wire is
    h(s_d) less the linear share of its poles' rise higher at every dropper (0 at the
    line's pinned ends): released onto the raised supports, it is then h higher at every
    dropper and support, as the design shape is held (within 1 mm)."""
    inst, prof = case.catenary.installation, case.catenary.irregularity
    if prof is None:
        return inst, np.zeros(len(mesh.dropper_layout))
    poles = layout.pole_s_m
    arm_poles = np.array([a.pole for a in mesh.arms], int)
    at_poles = np.zeros(len(poles))
    at_poles[arm_poles] = irregularity_mm(prof, poles[arm_poles])
    s_d = layout.dropper_s_m[mesh.dropper_layout]
    rise = 1e-3 * (irregularity_mm(prof, s_d) - np.interp(s_d, poles, at_poles))
    arms = at_poles[arm_poles] + np.asarray(inst.height_errors_mm or 0.0)
    return replace(inst, height_errors_mm=tuple(arms.tolist())), rise
