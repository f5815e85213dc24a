"""The pantograph base's prescribed motion along the track (method.md 7, 12).

The base is a point that follows the vehicle roof: r_0(s) = r_t(s) + A_t(s) [0, 0, h_roof],
s = s_0 + v t, its frame the track frame A_t(s); the case's base excitation moves it
relative to that frame (vertical, lateral, roll: passage.base_pose). Its pose at every
step time is tabulated once; between step times (Exudyn evaluates some functions at
other times) it is evaluated.
"""
from __future__ import annotations

import numpy as np
from exudyn.utilities import MarkerNodeCoordinate, NodePointGround, ObjectConnectorCoordinate

from ..catenary.statics import StaticState
from ..excitation import max_frequency_hz
from ..passage import Passage, base_pose
from ..pantographs import Pantograph


class BaseMotion:
    """The base's pose and velocity along the passage, and the Exudyn constraints that
    prescribe its velocity.

    Why its velocity and not its position: with positions prescribed, the trapezoidal
    rule leaves the base's velocity an undamped period-2 mode (v_n + v_n+1 = 2 (r_n+1 -
    r_n) / h, so an alternation of v is never seen by the positions); excited on curves,
    it kept the joints' multipliers alternating by hundreds of N at dt = 1.25 ms and
    Newton taking a second solve. The position this leaves to the integration drifts
    from the track's by ~2e-8 m per second of passage (5.4e-8 m after the 210 m of
    tests/data/short_curve.toml)."""

    def __init__(self, state: StaticState, pantograph: Pantograph, passage: Passage, ds_m: float):
        """ds_m: central-difference spacing of the base's velocity along the track [m]."""
        self.state, self.pantograph, self.passage, self.ds_m = state, pantograph, passage, ds_m
        self.excited = state.case.base_excitation.active
        if self.excited:  # the differences resolve the fastest motion: 1e-4 of its period
            f_max = max_frequency_hz(state.case.base_excitation, passage.speed_mps)
            self.ds_m = min(ds_m, 1e-4 * passage.speed_mps / f_max)
        self.start = base_pose(state, pantograph, passage.start_m)  # (r_0, A) where the passage starts
        steps = np.arange(passage.n_steps + 1) * passage.dt_s
        self.pose_r, self.pose_A = base_pose(state, pantograph, passage.s_at(steps))
        self.pose_v = self.velocity(passage.s_at(steps))
        self._t = None

    def velocity(self, s) -> np.ndarray:
        """The base's velocity [m/s] (global) at track positions s (n,): central differences
        of the base pose ds_m apart (the track's splines are C2), times the speed."""
        s = np.asarray(s, float)
        lo = np.maximum(s - self.ds_m, 0.0)
        hi = np.minimum(s + self.ds_m, self.state.track.length_m)
        dr = base_pose(self.state, self.pantograph, hi)[0] - base_pose(self.state, self.pantograph, lo)[0]
        return self.passage.speed_mps * dr / (hi - lo)[..., None]

    def rates_at_start(self) -> tuple[np.ndarray, np.ndarray]:
        """The base's velocity [m/s] and its frame's angular velocity [rad/s] (global) at the
        passage's start (the start velocities of the masses that move with it)."""
        r0, A0 = self.start
        if not self.excited:  # the track's own rates (the path every unexcited run has taken)
            dr, _, dA = self.state.track.pose_rates(self.passage.start_m, [0, 0, self.pantograph.roof_height_m])
            omega_skew = self.passage.speed_mps * dA @ A0.T
            return self.passage.speed_mps * dr, np.array([omega_skew[2, 1], omega_skew[0, 2], omega_skew[1, 0]])
        s = np.array([max(self.passage.start_m - self.ds_m, 0.0), self.passage.start_m + self.ds_m])
        A_lo, A_hi = base_pose(self.state, self.pantograph, s)[1]
        omega_skew = self.passage.speed_mps * (A_hi - A_lo) / (s[1] - s[0]) @ A0.T
        return self.velocity(np.array([self.passage.start_m]))[0], \
            np.array([omega_skew[2, 1], omega_skew[0, 2], omega_skew[1, 0]])

    def step_at(self, t) -> int | None:
        """The step whose time t is (the tables pose_r, pose_A, pose_v), or None."""
        k = int(round(t / self.passage.dt_s))
        return k if 0 <= k < len(self.pose_r) and abs(t - k * self.passage.dt_s) <= 1e-9 else None

    def at(self, t):
        """Prescribed base position and frame at t: from the table of step times, or
        evaluated (cached per time value: many calls share one t)."""
        k = self.step_at(t)
        if k is not None:
            return self.pose_r[k], self.pose_A[k]
        if t != self._t:
            self._t = t
            self._pose = base_pose(self.state, self.pantograph, float(self.passage.s_at(t)))
        return self._pose

    def frame_at(self, t) -> np.ndarray:
        return self.at(t)[1]

    def velocity_at(self, t) -> np.ndarray:
        k = self.step_at(t)
        return self.pose_v[k] if k is not None else self.velocity(float(self.passage.s_at(t)))

    def prescribe(self, mbs, base_node: int) -> None:
        """Constrain the base node's three velocities to the track's (velocity-level
        coordinate constraints; offsets set before every step by `move`, which Exudyn
        evaluates at the step's end time)."""
        ground = mbs.AddNode(NodePointGround(referenceCoordinates=[0.0, 0.0, 0.0]))
        g_marker = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=ground, coordinate=0))
        self.constraints = []
        for j in range(3):
            n_marker = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=base_node, coordinate=j))
            self.constraints.append(mbs.AddObject(ObjectConnectorCoordinate(
                markerNumbers=[g_marker, n_marker], offset=float(self.pose_v[0][j]), velocityLevel=True)))

    def move(self, mbs, t) -> np.ndarray:
        """Set the constraints' offsets to the track's velocity at t; returns that velocity."""
        vel = self.velocity_at(t)
        for j, c in enumerate(self.constraints):
            mbs.SetObjectParameter(c, "offset", float(vel[j]))
        return vel
