"""The tensioning devices at a tension section's ends (method.md 13; the case's
[catenary.tensioning]): balance weights through pulleys, or spring tensioners, per wire.

Without them every wire is anchored fixed at its section's ends (the mesh's anchors:
translations held). A tensioned anchor instead moves along the wire's end direction a
(pointing out of the line) and is held across it by stiff springs (TRANSVERSE_N_PER_M):

- a balance weight of mass m = T / (r g) through a pulley of ratio r pulls the wire with
  r m g = T whatever the anchor's position, and the wire sees its inertia r^2 m along a;
- a spring tensioner, preloaded to T, adds its stiffness k along a.

Either way the device's pull balances the wire's pre-stress at the anchor, so the
anchor's load from the tension (assemble.WireMatrices.f_tension) is dropped there: the
statics keep the end element's axial force at exactly T.

A section with weights at both ends is held along the track by its cantilevers (the
messenger supports' along-track stiffness, case.MessengerSupport) and, where the case
has one, its midpoint anchor (the case's [catenary.midpoint_anchor]): at its pole anchor
ropes hold the messenger along the wire's horizontal direction, and a tie holds the
contact wire to the messenger along it. Not modelled: the pulley's friction.
"""
from __future__ import annotations

import numpy as np

from ..case import Case
from ..constants import G
from .mesh import CW, MW, Mesh, horizontal_tangent, wire_of

TRANSVERSE_N_PER_M = 1e8  # a tensioned anchor's hold across its wire


def tensioned_anchors(case: Case, mesh: Mesh) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The anchors with a device: their nodes (k,), the wire's end direction out of the
    line (k, 3) and the wire kind (k,) (CW or MW)."""
    t = case.catenary.tensioning
    if t is None:
        return np.zeros(0, int), np.zeros((0, 3)), np.zeros(0, int)
    nodes, axes, kinds = [], [], []
    for chain in (c for c in mesh.chains if c.kind in (CW, MW)):
        ends = {"both": (0, -1), "first": (0,), "last": (-1,)}[t.ends]
        for end in ends:
            a, b = chain.nodes[end], chain.nodes[1 if end == 0 else -2]
            axis = mesh.xyz[a] - mesh.xyz[b]
            nodes.append(int(a))
            axes.append(axis / np.linalg.norm(axis))
            kinds.append(chain.kind)
    return np.array(nodes, int), np.array(axes), np.array(kinds, int)


def device_blocks(case: Case, mesh: Mesh) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The tensioned anchors (k,) and the devices' stiffness and mass (k, 3, 3) on their
    translations: TRANSVERSE_N_PER_M (I - a a^T) plus, for a spring tensioner, k a a^T;
    a balance weight's inertia r^2 m a a^T (m = T / (r g))."""
    t = case.catenary.tensioning
    nodes, axes, kinds = tensioned_anchors(case, mesh)
    outer = np.einsum("ki,kj->kij", axes, axes)
    across = TRANSVERSE_N_PER_M * (np.eye(3) - outer)
    if not len(nodes):
        return nodes, across, outer
    if t.device == "spring":
        k_along = np.where(kinds == CW, t.contact_wire_N_per_m, t.messenger_wire_N_per_m)
        return nodes, across + k_along[:, None, None] * outer, np.zeros_like(outer)
    tension = np.array([wire_of(case, k).tension_N for k in kinds])
    weight_kg = tension / (t.pulley_ratio * G)
    return nodes, across, (t.pulley_ratio ** 2 * weight_kg)[:, None, None] * outer


def midpoint_anchor_blocks(case: Case, mesh: Mesh) -> tuple[np.ndarray, np.ndarray]:
    """The midpoint anchors' springs: node pairs (k, 2) (contact wire, messenger at the
    anchor's pole) and their stiffness on those translations (k, 6, 6): the tie
    k a a^T between the two, the ropes k a a^T from the messenger to ground, a the wire's
    horizontal direction there."""
    m = case.catenary.midpoint_anchor
    if m is None:
        return np.zeros((0, 2), int), np.zeros((0, 6, 6))
    sites = [a for a in mesh.arms if a.pole in m.poles]
    pairs = np.array([(a.cw_node, a.mw_node) for a in sites], int)
    a = horizontal_tangent(mesh, pairs[:, 1])
    aa = m.stiffness_N_per_m * np.einsum("ki,kj->kij", a, a)
    blocks = np.zeros((len(sites), 6, 6))
    blocks[:, :3, :3], blocks[:, :3, 3:], blocks[:, 3:, :3] = aa, -aa, -aa
    blocks[:, 3:, 3:] = 2.0 * aa  # the tie's and the ropes'
    return pairs, blocks
