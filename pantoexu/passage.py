"""What both dynamic solvers share: the passage of the pantographs over the static catenary.

Time t [s] maps to the leading pantograph's track position s = start_m + v t; a train's
pantograph k runs offset_m[k] behind it, at s - offset_m[k] (Passage.for_pantograph
gives its own passage). Every pantograph starts in contact, its head placed on the
static wire with the penetration F0 / K of its static force, and runs at constant speed
until the leading one reaches end_m. A train no longer than the line's first span starts
together, its last pantograph where the case starts (2 m past the first pole by
default); a longer one's pantographs more than a span behind the leading one enter the
line there one by one, each at the first step it is there (entry_steps;
pantoexu.entering), its quasi-static contact added to the wire's state then, so that no
pantograph starts further along than a span and carries its start's reflection at the
first anchor into the line (notes/dynamics.md). Both solvers fill the same :class:`Run`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from .catenary.assemble import node_dofs
from .catenary.statics import StaticState
from .catenary.statics import solve_static
from .contact import WireGeometry, contact, global_dofs, nodal_load, wire_geometry
from .errors import SimulationError
from .excitation import base_offset
from .laws.penalty import penetration_m
from .pantographs import Pantograph, model_of


@dataclass(frozen=True)
class Passage:
    speed_mps: float
    dt_s: float
    start_m: float
    end_m: float
    n_steps: int
    contact_stiffness: float
    wire_radius_m: float
    wires: tuple[WireGeometry, ...]  # contact wires, one per section
    offsets_m: tuple[float, ...] = (0.0,)  # each pantograph's distance behind the leading one [m]
    entry_steps: tuple[int, ...] = (0,)  # the step at which each pantograph enters the line

    @property
    def duration_s(self) -> float:
        return self.n_steps * self.dt_s

    def s_at(self, t):
        """The leading pantograph's position [m] at times t [s]."""
        return self.start_m + self.speed_mps * np.asarray(t)

    def for_pantograph(self, k: int) -> "Passage":
        """Pantograph k's own passage: the same times, its positions offset_m[k] behind."""
        if k == 0 and len(self.offsets_m) == 1:
            return self
        off = self.offsets_m[k]
        return replace(self, start_m=self.start_m - off, end_m=self.end_m - off, offsets_m=(0.0,), entry_steps=(0,))

    def entered(self, step: int) -> int:
        """How many pantographs (the leading one first) are on the line at `step`."""
        return sum(1 for n in self.entry_steps if n <= step)

    @property
    def enters(self) -> bool:
        """Whether a pantograph enters the line after the start (the run goes in phases)."""
        return any(self.entry_steps)


def plan_passage(state: StaticState, dt_s: float | None = None, start_m: float | None = None,
                 end_m: float | None = None) -> Passage:
    """Speed, step and extent of a run; start_m and end_m are the leading pantograph's.
    Default extent: the running line from lead_start_m to 2 m clear of its last pole
    (layout.running_poles: an anchoring span is not run under). A
    pantograph behind where the case starts (case_start_m) enters the line there when it
    gets there (entry_steps; pantoexu.entering)."""
    case = state.case
    poles = state.layout.pole_s_m
    v = case.run.speed_kmh / 3.6
    dt = dt_s or case.run.dt_s
    offsets = tuple(p.offset_m for p in case.pantographs)
    start = start_m if start_m is not None else lead_start_m(state)
    end = end_m if end_m is not None else poles[state.layout.running_poles[1]] - 2.0
    if not (poles[0] < start < end < poles[-1]):
        raise ValueError(f"passage {start:g}..{end:g} m must lie inside the catenary {poles[0]:g}..{poles[-1]:g} m")
    n = int(round((end - start) / v / dt))
    wires = tuple(wire_geometry(c.nodes, state.mesh.xyz) for c in state.mesh.cw_chains())
    return Passage(v, dt, start, start + n * v * dt, n, case.contact.stiffness_N_per_m,
                   case.catenary.contact_wire.radius_m, wires, offsets,
                   entry_steps(start, offsets, min(case_start_m(state), start), v * dt))


def entry_steps(start_m: float, offsets_m, entry_m: float, step_m: float) -> tuple[int, ...]:
    """The step at which each pantograph (offsets_m behind the leading one, which starts at
    start_m) is first at or past entry_m [m]: 0 for those already there (to within a
    micrometre: a phase of a run starts where its last pantograph entered)."""
    return tuple(0 if start_m - off >= entry_m - 1e-6 else int(math.ceil((entry_m - start_m + off) / step_m - 1e-9))
                 for off in offsets_m)


def solver_inputs(state: StaticState, dt_s: float | None = None, uplift_N=None,
                  start_m: float | None = None, end_m: float | None = None):
    """The pantographs (tuple, the leading one first; with the uplift override: one force
    for every pantograph, or a sequence of one each) and the passage both solvers run."""
    case = state.case if uplift_N is None else state.case.with_uplift(uplift_N)
    return (tuple(model_of(p, case.run.speed_kmh) for p in case.pantographs),
            plan_passage(state, dt_s, start_m, end_m))


def base_pose(state: StaticState, pantograph: Pantograph, s):
    """Base position r_0 [m] and frame A (columns xi, eta, zeta; global) at track position s
    [m] (scalar or array; method.md 7), moved relative to the track frame by the case's
    base excitation (method.md 12). The excitation's time is the train's: t = (s - s_0) / v
    with s_0 the case's start position and v its speed, so that every model of a run (a
    moving window's too) sees one motion."""
    exc = state.case.base_excitation
    if not exc.active:
        return state.track.pose(s, [0.0, 0.0, pantograph.roof_height_m])
    r_t, A_t = state.track.pose(s, [0.0, 0.0, 0.0])
    t = (np.asarray(s, float) + pantograph.offset_m - lead_start_m(state)) / (state.case.run.speed_kmh / 3.6)
    y, z, phi = base_offset(exc, t, np.asarray(s, float))
    c, si = np.cos(phi), np.sin(phi)
    o, one = np.zeros_like(phi), np.ones_like(phi)
    R = np.stack([np.stack([one, o, o], -1), np.stack([o, c, -si], -1), np.stack([o, si, c], -1)], -2)  # roll about xi
    local = np.einsum("...ij,...j->...i", R, np.stack([o, y, pantograph.roof_height_m + z], -1))
    return r_t + np.einsum("...ij,...j->...i", A_t, local), A_t @ R


def train_time_s(state: StaticState, passage: Passage, t):
    """The train's time [s] at a model's time t: 0 when the leading pantograph is at its
    case start (base_pose's convention), so every model of a run sees one wind and one
    base motion."""
    return (passage.s_at(t) - lead_start_m(state)) / passage.speed_mps


def case_start_m(state: StaticState) -> float:
    """Where the case's passage starts [m]: run.start_m, or 2 m past the first pole in
    running (layout.running_poles; where the last pantograph starting with the leading one
    starts, and where the others enter the line)."""
    start = state.case.run.start_m
    return float(start) if start is not None else float(state.layout.pole_s_m[state.layout.running_poles[0]]) + 2.0


def lead_start_m(state: StaticState) -> float:
    """Where the case's leading pantograph starts [m]: where the case starts, plus the
    offset of the last pantograph within a span of it (those start together; the others
    enter the line after it, pantoexu.entering)."""
    poles, first = state.layout.pole_s_m, state.layout.running_poles[0]
    return case_start_m(state) + state.case.together_offset_m(float(poles[first + 1] - poles[first]))


def strip_penetration_m(pantograph: Pantograph, force_N, contact_stiffness: float):
    """Each strip's penetration [m] with the head pressing force_N, shared equally by its
    strips (static, on a level wire)."""
    return penetration_m(force_N / pantograph.strips, contact_stiffness)


def strip_contacts(state: StaticState, pantograph: Pantograph, passage: Passage, s: float,
                   u: np.ndarray | None = None) -> tuple[float, list, np.ndarray]:
    """Strips' position z3 along zeta_0 above the base at s (all strips at one height)
    pressing F0 (shared equally) on the wire u (default: the static state) held rigid;
    per strip (wire, contact point) of the lowest wire under it; zeta_0."""
    r0, A = base_pose(state, pantograph, s)
    zeta = A[:, 2]
    u = state.u if u is None else u
    z3 = state.case.catenary.contact_wire_height_m - pantograph.roof_height_m
    for _ in range(3):
        under = []
        for strip in range(pantograph.strips):
            ra, rb = pantograph.strip_ends(r0 + z3 * zeta, A, strip)
            hits = [(w, contact(w, global_dofs(w), u, ra, rb, zeta, passage.contact_stiffness,
                                passage.wire_radius_m, 0)) for w in passage.wires]
            hits = [h for h in hits if h[1] is not None and h[1].on_strip]
            if not hits:
                raise SimulationError(f"no contact wire above the pantograph at s = {s:.1f} m")
            under.append(min(hits, key=lambda h: h[1].gap_m))  # the lowest wire touches first
        gap = under[0][1].gap_m if len(under) == 1 else float(np.mean([cp.gap_m for _, cp in under]))
        z3 += gap + strip_penetration_m(pantograph, pantograph.F0, passage.contact_stiffness)
    return z3, under, zeta


def rigid_wire_head_height(state: StaticState, pantograph: Pantograph, passage: Passage, s: float,
                           u: np.ndarray | None = None):
    """Strips' position z3 along zeta_0 above the base at s pressing F0 on the wire u
    (default: the static state) held rigid, and the first strip's lowest wire's contact
    point (strip_contacts: every strip's)."""
    z3, under, zeta = strip_contacts(state, pantograph, passage, s, u)
    return z3, under[0][0], under[0][1], zeta


def working_height_m(state: StaticState, pantograph: Pantograph, passage: Passage) -> float:
    """The head's working height along zeta_0 above the roof [m]: pressing its static
    force F0 on a rigid wire at the design contact-wire height (method.md 13). The frame
    spring takes its reference here, so a pantograph presses F0 at that height wherever a
    run starts; where the wire hangs lower (pre-sag), the frame spring gives
    k_s x (working height - head height) more."""
    return (state.case.catenary.contact_wire_height_m - pantograph.roof_height_m - passage.wire_radius_m
            + strip_penetration_m(pantograph, pantograph.F0, passage.contact_stiffness))


def rigid_wire_start(state: StaticState, pantograph: Pantograph, passage: Passage, s: float) -> tuple[float, float]:
    """The static force [N] and head height z3 [m] of the pantograph pressed on the static
    wire held rigid at s: F = F0 - k_s (z3 - z3_work) with the penetration F / (S K) (S
    strips), so F = (F0 - k_s (z3_F0 - F0 / (S K) - z3_work)) / (1 + k_s / (S K)), z3_F0 the
    head's height pressing F0."""
    z3_f0 = rigid_wire_head_height(state, pantograph, passage, s)[0]
    k_s, K = pantograph.static_stiffness_N_per_m, passage.contact_stiffness
    touch = z3_f0 - strip_penetration_m(pantograph, pantograph.F0, K)
    F = (pantograph.F0 - k_s * (touch - working_height_m(state, pantograph, passage))) / (1.0 + k_s / (pantograph.strips * K))
    return F, touch + strip_penetration_m(pantograph, F, K)


@dataclass(frozen=True)
class QuasiStaticContact:
    """The pantographs pressing on the elastic static catenary at one position.

    Per pantograph (P,), the leading one first: forces_N = F0 - k_s (z3 - z3_work), the
    static force with the head at z3 (the frame spring's reference is the working height
    z3_work, working_height_m, wherever the run starts); rise the head's static rise against
    the elastic wire relative to a rigid one (wire deflection under the contact forces plus
    the change of penetration), z3s_m the head's position above its base; u: catenary
    displacement with those forces applied; taut: the droppers' state. force_N, rise_m,
    z3_m: the leading pantograph's.
    """

    forces_N: np.ndarray
    rises_m: np.ndarray
    u: np.ndarray
    z3s_m: np.ndarray
    taut: np.ndarray

    @property
    def force_N(self) -> float:
        return float(self.forces_N[0])

    @property
    def rise_m(self) -> float:
        return float(self.rises_m[0])

    @property
    def z3_m(self) -> float:
        return float(self.z3s_m[0])


def quasi_static_contact(state: StaticState, pantographs, passage: Passage, s: float,
                         iterations: int = 8) -> QuasiStaticContact:
    """Static equilibrium of the pantographs (one Pantograph or a sequence, each at
    its offset_m behind s, the leading one's position [m]) and the catenary (droppers may
    slacken)."""
    pantographs = (pantographs,) if isinstance(pantographs, Pantograph) else tuple(pantographs)
    b, z3_rigid = [], []
    for pantograph in pantographs:  # b: the unit head force, shared equally by the strips
        z3, under, zeta = strip_contacts(state, pantograph, passage, s - pantograph.offset_m)
        bk = np.zeros(len(state.u))
        for wire, cp in under:
            dofs = node_dofs(wire.nodes[cp.element:cp.element + 2])
            load = nodal_load(wire, cp.element, cp.xi, zeta)
            bk[dofs.ravel()] += load if len(under) == 1 else load / len(under)
        b.append(bk)
        z3_rigid.append(z3)
    drop = state.droppers
    all_taut = np.ones(len(state.l0_m), bool)
    K_wires = state.K - drop.stiffness(state.l0_m, all_taut)
    f_wires = state.f0 - drop.load(state.l0_m, all_taut)
    K_pen = passage.contact_stiffness
    F0 = np.array([p.F0 for p in pantographs])
    k1 = np.array([p.static_stiffness_N_per_m for p in pantographs])
    # each head's height on the rigid wire above its working height (the wire's static sag there)
    above_work = np.array(z3_rigid) - np.array([working_height_m(state, p, passage) for p in pantographs])
    F, taut = F0 - k1 * above_work, state.taut
    factors = {}  # the stiffness' LU per taut set: only the load changes between iterations

    def solved(F, taut):
        load = F[0] * b[0]
        for Fk, bk in zip(F[1:], b[1:]):
            load = load + Fk * bk
        sol = solve_static(K_wires, f_wires + load, state.fixed, drop, state.l0_m, taut, factors=factors)
        rise = np.array([float(bk @ (sol.u - state.u)) for bk in b]) \
            + np.array([strip_penetration_m(p, f0 - f, K_pen) for p, f0, f in zip(pantographs, F0, F)])
        return sol, rise

    for _ in range(iterations):
        sol, rise = solved(F, taut)
        F_new = F0 - k1 * (rise + above_work)
        done = bool(np.all(np.abs(F_new - F) < 1e-9 * F0))
        F, taut = F_new, sol.taut
        if done:
            break
    sol, rise = solved(F, taut)
    return QuasiStaticContact(F, rise, sol.u, np.array(z3_rigid) + rise, sol.taut)


def entering_contact(state: StaticState, pantograph: Pantograph, passage: Passage, s_m: float,
                     u: np.ndarray) -> tuple[float, float, np.ndarray, np.ndarray]:
    """A pantograph (offset_m behind the leading one at s_m [m]) entering the line on the
    wire's current displacement u (n_dofs,) [m] (pantoexu.entering): its quasi-static
    contact on the static line, with its head raised by what the wire at the contact point
    is above its static place there. Returns its force [N], its head's height above the
    base [m], the wire's static deflection under it (n_dofs,) [m] and the droppers' taut
    set (D,) with it. The deflection is taken whole within a span of the contact point and
    tapered to zero (cos^2) over the next span: its tail further along (-0.01 mm 200 m
    on, on the benchmark line) would be a jolt, all at once, to a pantograph there."""
    start = quasi_static_contact(state, (pantograph,), passage, s_m)
    at = s_m - pantograph.offset_m
    span = float(state.layout.pole_s_m[1] - state.layout.pole_s_m[0])
    d = np.abs(state.mesh.node_s_m[np.arange(len(state.u)) // 6] - at)
    weight = np.where(d <= span, 1.0, np.cos(0.5 * np.pi * np.clip(d / span - 1.0, 0.0, 1.0)) ** 2)
    du = (start.u - state.u) * weight
    dynamic = strip_contacts(state, pantograph, passage, at, u + du)[0] - strip_contacts(state, pantograph, passage, at,
                                                                                         start.u)[0]
    return start.force_N, start.z3_m + dynamic, du, start.taut


@dataclass(frozen=True)
class Snapshots:
    """Deformed shapes recorded during a run, for images (pantoexu render).

    t [s] (F,); s_m [m] (F,) pantograph position; node_u_m [m] (F, N, 3) translation of
    every FE node from the reference mesh (the static deflection included), float32;
    head_m [m] (F, 3) global position of the head (strip centre).
    """

    t: np.ndarray
    s_m: np.ndarray
    node_u_m: np.ndarray
    head_m: np.ndarray


@dataclass
class Run:
    """Time series of one simulated passage (both solvers fill it the same way).

    Arrays per recorded step: t [s], s [m] (pantograph position), force [N] (raw total
    contact force), lateral [m] (contact point on the strip, left +), arm_dz [m]
    (T, A): vertical displacement of the CW at each steady arm relative to static;
    wire_force [N] (T, W): the contact force of each contact wire (one per section, in
    section order; more than one is non-zero only in an overlap), all strips' together;
    strip_force [N] (T, S): each strip's force (the leading strip first) of a head with
    more than one (None for one strip). force is the head's total (what EN 50317 measures).

    A train's run describes its leading pantograph so (offset_m 0); `followers` holds the
    others' runs, in order, each with its own s, force, lateral and wire_force, its
    offset_m and the same t and arm_dz. `pantographs`: all of them, the leading first.
    """

    case: str
    solver: str
    speed_kmh: float
    dt_s: float
    dofs: int
    uplift_force_N: float
    window_m: tuple[float, float]
    filter_hz: float
    arm_s_m: np.ndarray
    t: np.ndarray
    s: np.ndarray
    force: np.ndarray
    lateral: np.ndarray
    arm_dz: np.ndarray
    wire_force: np.ndarray
    wall_time_s: float = 0.0
    info: dict = field(default_factory=dict)
    snapshots: Snapshots | None = None
    # the sensors a user's on_build added, by name: (T, 1 + k) arrays [t, values...], t the
    # passage's time (one series over the whole passage, a moving window's pieces joined)
    sensors: dict = field(default_factory=dict)
    offset_m: float = 0.0
    strip_force: np.ndarray | None = None
    followers: tuple["Run", ...] = ()

    @property
    def pantographs(self) -> tuple["Run", ...]:
        return (self,) + tuple(self.followers)


def train_run(passage: Passage, uplift_N, t, force, lateral, wire_force, strip_force=None, strips=None,
              **fields) -> Run:
    """A Run of every pantograph of `passage` from a Recorder's arrays (force, lateral
    (T, P), wire_force (T, P, W), strip_force (T, P, S) or None): the leading one's with the
    others as its followers. uplift_N (P,): each one's static uplift; strips (P,): how many
    strips each head has (None: one each); fields: Run's other fields."""
    def one(k, **extra):
        off = passage.offsets_m[k]
        n_strips = strips[k] if strips is not None else 1
        return Run(t=t, s=passage.s_at(t) - off if off else passage.s_at(t), force=force[:, k],
                   lateral=lateral[:, k], wire_force=wire_force[:, k], uplift_force_N=float(uplift_N[k]),
                   offset_m=off, strip_force=strip_force[:, k, :n_strips] if n_strips > 1 else None, **fields, **extra)
    lead = one(0)
    if len(passage.offsets_m) > 1:
        lead.followers = tuple(replace(one(k), info={}, snapshots=None, sensors={})
                               for k in range(1, len(passage.offsets_m)))
    return lead


class Recorder:
    """Preallocated arrays filled step by step: force, lateral (n, P), wire_force (n, P, W)
    of P pantographs, arm_dz (n, A); with heads of up to `strips` strips, strip_force
    (n, P, strips)."""

    def __init__(self, n: int, n_arms: int, n_wires: int, n_pantographs: int = 1, strips: int = 1):
        self.t = np.full(n, np.nan)
        self.force = np.full((n, n_pantographs), np.nan)
        self.lateral = np.full((n, n_pantographs), np.nan)
        self.arm_dz = np.full((n, n_arms), np.nan)
        self.wire_force = np.full((n, n_pantographs, n_wires), np.nan)
        self.strip_force = np.zeros((n, n_pantographs, strips)) if strips > 1 else None
        self.k = 0

    def add(self, t, wire_force, lateral, arm_dz, strip_force=None):
        """wire_force (P, W) [N], lateral (P,) [m] of each pantograph, arm_dz (A,) [m];
        strip_force: each pantograph's force per strip (P lists) [N], with several strips."""
        k = self.k
        self.t[k], self.lateral[k] = t, lateral
        self.wire_force[k] = wire_force
        self.force[k] = [sum(w) for w in wire_force]
        self.arm_dz[k] = arm_dz
        if self.strip_force is not None:
            for p, forces in enumerate(strip_force):
                self.strip_force[k, p, :len(forces)] = forces
        self.k += 1

    def trimmed(self):
        """t, force, lateral, arm_dz, wire_force, strip_force up to the last recorded step."""
        k = self.k
        strips = self.strip_force[:k] if self.strip_force is not None else None
        return self.t[:k], self.force[:k], self.lateral[:k], self.arm_dz[:k], self.wire_force[:k], strips


class SnapshotRecorder:
    """Keeps the deformed shape every `every_s` seconds of simulated time (0: never)."""

    def __init__(self, every_s: float, dt_s: float):
        self.every = max(1, int(round(every_s / dt_s))) if every_s > 0 else 0
        self.frames = []

    def due(self, step: int) -> bool:
        return self.every > 0 and step % self.every == 0

    def add(self, t: float, s: float, node_u: np.ndarray, head: np.ndarray) -> None:
        self.frames.append((t, s, node_u.astype(np.float32), np.array(head, float)))

    def result(self) -> Snapshots | None:
        if not self.frames:
            return None
        t, s, u, h = zip(*self.frames)
        return Snapshots(np.array(t), np.array(s), np.stack(u), np.stack(h))
