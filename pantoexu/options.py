"""Numerical policy of the dynamic solvers, as frozen option objects passed in.

Nothing here changes the physics a case describes: these are the tolerances, refresh
rules and patch sizes that decide how fast, and to which precision beyond Newton's
tolerance, the monolithic model and the moving window reach the same equations'
solution. The defaults are what the validation records in notes/ were measured with.
Pass them explicitly, ``MonolithicModel(state, options=ModelOptions(...))`` or
``simulate(state, options=...)``; change one field with ``dataclasses.replace``.

>>> from dataclasses import replace
>>> from pantoexu.options import ModelOptions
>>> opts = ModelOptions()
>>> opts.jacobian.min_steps, opts.newton.relative_tolerance, opts.droppers.slots
(100, 1e-05, 96)
>>> replace(opts, jacobian=replace(opts.jacobian, min_steps=1)).jacobian.min_steps
1
"""
from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class JacobianPolicy:
    """When the kept Jacobian (modified Newton) and the prismatic joints' held rows are
    refreshed on a track whose normal zeta turns.

    turn_rad: refresh when zeta has turned this far off the held rows [rad] ...
    min_steps: ... but not more often (a refresh costs ~11 ms, about nine window steps;
    in transitions, where zeta turns 1e-3 rad in fewer steps, every 25 steps cost a
    fifth of the time for 3e-5 N less error than every 100) ...
    max_steps: ... and at least this often.
    end_turn_rad: near a model's end (a window's: the next model starts aligned) a due
    refresh is skipped if the turn, growing at its rate since the last alignment, stays
    below this at the end (a window on a circular curve then needs none).
    frame_tol: a frame that moved less than this since the rows were aligned has not turned.
    """

    turn_rad: float = 1e-3
    min_steps: int = 100
    max_steps: int = 1000
    end_turn_rad: float = 2e-3
    frame_tol: float = 1e-12


@dataclass(frozen=True)
class NewtonOptions:
    """Exudyn's Newton iteration and the checks around it.

    relative_tolerance: 1e-3 let a pantograph against a rigid wire on R = 1500 m gain
    energy and run away after 13 s; 1e-4 left a bias of up to 0.3 % in the statistics on
    the R = 4000 m curve (the kept Jacobian has the joints' old directions); 1e-5 matches
    a 1e-10 run to 0.002 N at the same cost, and straight steps still take one solve.
    absolute_tolerance, max_iterations: Exudyn's.
    discontinuous_iterations: how often a step may be repeated for a changed slack set.
    predicted_load_tol_N: the loads predicted in a step's first iteration are kept for its
    convergence check when they match the converged state's to this [N] (else the step
    is repeated with the loads re-solved in every iteration).
    contact_solve: solve the contact forces and slack droppers' loads with the step's
    linear model inside the iteration (step_compliance); False: the plain fixed-point
    iteration, the same converged result in more iterations.
    """

    relative_tolerance: float = 1e-5
    absolute_tolerance: float = 1e-9
    max_iterations: int = 25
    discontinuous_iterations: int = 8
    predicted_load_tol_N: float = 1e-3
    contact_solve: bool = True


@dataclass(frozen=True)
class DropperOptions:
    """Dropper slackening in the monolithic model.

    slots: droppers that may be slack at once (each slot is two loads Exudyn evaluates in
    every residual; more slack at once stop the run with DropperSlotsFull).
    slack_tol_N: a dropper changes state only when |N| exceeds this (no chattering at 0).
    behind_m, ahead_m, candidate_N: the step solve predicts the slack set from the slack
    droppers and the taut ones from behind_m behind to ahead_m ahead of the pantograph
    whose force is below candidate_N (10 N already caught every change on the test
    stretches; one missed is caught after Newton, at the cost of a repeated step).
    """

    slots: int = 96
    slack_tol_N: float = 1e-3
    behind_m: float = 25.0
    ahead_m: float = 12.0
    candidate_N: float = 20.0

    def __post_init__(self):
        if isinstance(self.slots, bool) or int(self.slots) != self.slots or self.slots < 1:
            raise ValueError(f"DropperOptions.slots = {self.slots!r}; allowed: a whole number >= 1")


@dataclass(frozen=True)
class StepSolveOptions:
    """The patches on which the step solve finds the loads' influences (step_compliance).

    reach_m: first guess of how far a response must be kept, grown by half until tol holds;
    margin_m: loads this far from a patch's centre share its factorisation;
    tol: the largest response at the patch edge relative to its peak (the loads'
    relative error; 1e-6 takes the same residuals per step as 1e-9 at two-thirds of the
    cost); edge_m: the patch edge, the outer band where that must hold;
    patches_kept, elements_kept, droppers_kept: how many factorised patches and
    influences of contact elements and slack droppers are kept.
    """

    reach_m: float = 15.0
    margin_m: float = 15.0
    tol: float = 1e-6
    edge_m: float = 6.0
    patches_kept: int = 8
    elements_kept: int = 16
    droppers_kept: int = 256


@dataclass(frozen=True)
class ModelOptions:
    """Everything numerical the monolithic model is built with.

    node_group: FE nodes per Exudyn node of the catenary (Exudyn gathers each node's
    coordinates in every residual — one per FE node costs ~10 us more per residual of a
    window — and each coordinate load costs in proportion to its node's size: one node
    for all cost 5.9 ms per step).
    base_velocity_ds_m: central-difference spacing of the base's velocity along the track.
    stage_gap_m: spacing of m1, m2 below the head along zeta (geometry only, no physics).
    marker_margin_m, marker_reach_m: contact-wire coordinates get load markers this far
    beyond the passage's ends and this far from the track in plan.
    runaway_m: a head or steady-arm displacement beyond this stops the run as a divergence.
    """

    jacobian: JacobianPolicy = field(default_factory=JacobianPolicy)
    newton: NewtonOptions = field(default_factory=NewtonOptions)
    droppers: DropperOptions = field(default_factory=DropperOptions)
    step_solve: StepSolveOptions = field(default_factory=StepSolveOptions)
    node_group: int = 4
    base_velocity_ds_m: float = 1e-3
    stage_gap_m: float = 0.15
    marker_margin_m: float = 10.0
    marker_reach_m: float = 3.0
    runaway_m: float = 1.5


@dataclass(frozen=True)
class TurbulenceOptions:
    """How finely the turbulent wind's field is sampled (pantoexu.wind.TurbulentDrag).

    dx_m: the field's points along the line [m]; the nodes between two take it linearly.
    At 25 m/s and Davenport's C = 8 the coherence over 2 m is 0.53 at 1 Hz and 0.04 at
    5 Hz: finer points would add only what no wire element resolves.
    dt_s: its steps in time [s] (linear between them): 25 Hz Nyquist, above the 20 Hz
    the statistics keep; the spectrum there is 1e-3 of its peak.
    min_duration_s: the shortest field generated [s]; it is periodic over its duration,
    which is at least the time the train takes over the whole line.
    """

    dx_m: float = 2.0
    dt_s: float = 0.02
    min_duration_s: float = 20.0


@dataclass(frozen=True)
class WindowOptions:
    """The moving catenary window (pantoexu.window).

    sponge_spans: the absorbing layer at each cut end [spans]; sponge_1ps: its peak
    damping rate [1/s], sigma(d) = sponge_1ps (d / sponge)^2 of the mass at depth d;
    dropper_slots: droppers that may be slack at once in a window's first model (a window
    that needs more runs again from the same handover with twice as many; the results do
    not depend on it). model: the options of every window's monolithic model.
    """

    sponge_spans: int = 1
    sponge_1ps: float = 30.0
    dropper_slots: int = 16
    model: ModelOptions = field(default_factory=ModelOptions)
