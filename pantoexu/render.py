"""Offscreen images of the deformed catenary and the pantograph (Exudyn's raytracer).

No display is needed: the scene is built as ground graphics of an otherwise empty
Exudyn system and raytraced with ``SC.renderer.RedrawAndGetImage(useRaytracer=True)``
(../shared/exudyn-notes.md); the camera is set through the renderer state, which the
raytracer honours. matplotlib then adds a title with units and writes the PNG
atomically.

A frame is one deformed shape: the translation of every FE node from the reference
mesh and the head's global position (Run.snapshots, or the static state). Dynamic
displacements (from the static state) are drawn exaggerated by `scale`, so that the
uplift of a few centimetres can be seen next to a 1.2 m encumbrance; the title says by
how much.

Example
-------
>>> import tempfile
>>> from pantoexu import initialise, load_case
>>> from pantoexu.render import render_case
>>> out = tempfile.mkdtemp()
>>> paths = render_case(initialise(load_case("tests/data/short_straight.toml")), out + "/static.png")
>>> [p.name for p in paths]
['static.png']

`render_run(run_dir, "passage.png", time_s=8.0)` does the same for a run folder's snapshots.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .catenary.mesh import CW
from .catenary.statics import StaticState
from .pantographs import model_of
from .passage import Snapshots, base_pose, plan_passage, rigid_wire_head_height
from .results import read_snapshots

# section colours (CW, MW) and the rest of the scene, RGBA
_WIRE_COLOURS = [((0.80, 0.45, 0.10, 1.0), (0.45, 0.25, 0.05, 1.0)),
                 ((0.10, 0.45, 0.80, 1.0), (0.05, 0.25, 0.45, 1.0)),
                 ((0.15, 0.60, 0.25, 1.0), (0.08, 0.35, 0.12, 1.0))]
_GREY, _DARK, _RED = (0.6, 0.6, 0.62, 1.0), (0.25, 0.25, 0.28, 1.0), (0.8, 0.1, 0.1, 1.0)
EYE = (-1.0, -0.6, 0.35)  # eye direction: along travel, towards the masts, up (camera from behind)


class RenderError(ValueError):
    """A render request the data cannot serve (no snapshots, time outside the run)."""


@dataclass(frozen=True)
class Frame:
    """One deformed shape: t [s], pantograph position s [m], node translations (N, 3)
    [m] from the reference mesh, head position (3,) [m] (global)."""

    t_s: float
    s_m: float
    node_u_m: np.ndarray
    head_m: np.ndarray
    force_N: float | None = None


def static_frame(state: StaticState, s_m: float) -> Frame:
    """The static catenary with the pantograph pressing its static uplift at s (rigid wire)."""
    pantograph = model_of(state.case.pantograph, state.case.run.speed_kmh)
    passage = plan_passage(state)
    z3, _, cp, _ = rigid_wire_head_height(state, pantograph, passage, s_m)
    r0, A = base_pose(state, pantograph, s_m)
    return Frame(0.0, s_m, state.u.reshape(-1, 6)[:, :3], r0 + z3 * A[:, 2], pantograph.F0)


def frames_from_snapshots(snaps: Snapshots, run_t=None, run_force=None) -> list[Frame]:
    frames = []
    for i in range(len(snaps.t)):
        f = None
        if run_t is not None:
            f = float(run_force[int(np.argmin(np.abs(run_t - snaps.t[i])))])
        frames.append(Frame(float(snaps.t[i]), float(snaps.s_m[i]), snaps.node_u_m[i].astype(float),
                            snaps.head_m[i], f))
    return frames


def render_frame(state: StaticState, frame: Frame, out: str | Path, scale: float = 10.0,
                 reach_m: float = 70.0) -> Path:
    """Raytrace `frame` (the line within reach_m of the pantograph) into the PNG `out`."""
    import exudyn as exu

    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    scene, centre, eye_dir = _scene(state, frame, scale, reach_m)
    mbs.CreateGround(graphicsDataList=scene)
    mbs.Assemble()
    _quiet(SC)
    _camera(SC, centre, eye_dir, half_height_m=6.0)
    img = np.asarray(SC.renderer.RedrawAndGetImage(useRaytracer=True))
    title = (f"{state.case.name}: t = {frame.t_s:.3f} s, pantograph at s = {frame.s_m:.1f} m"
             + (f", contact force {frame.force_N:.0f} N" if frame.force_N is not None else "")
             + f"; dynamic displacements x{scale:g}")
    return _save(img, title, out)


def render_run(run_dir: str | Path, out: str | Path, time_s: float | None = None, frames: int = 0,
               scale: float = 10.0) -> list[Path]:
    """Images from a run directory written by `pantoexu run` (case.toml, snapshots.npz).

    One image at time_s (default: the snapshot nearest the middle of the analysis
    window), or `frames` images spread over the passage, named OUT_000.png, ...
    """
    from .case import load_case
    from .model import initialise

    run_dir = Path(run_dir)
    for name in ("case.toml", "snapshots.npz"):
        if not (run_dir / name).exists():
            raise RenderError(f"{run_dir / name} is missing: render needs a run directory written by "
                              "'pantoexu run' with snapshots (--snapshots > 0, whole line: a run with the moving "
                              "catenary window keeps none)")
    state = initialise(load_case(run_dir / "case.toml"))
    snaps = read_snapshots(run_dir / "snapshots.npz")
    t_run, f_run = _run_force(run_dir)
    all_frames = frames_from_snapshots(snaps, t_run, f_run)
    return _render_selection(state, all_frames, out, time_s, frames, scale)


def render_case(state: StaticState, out: str | Path, time_s: float | None = None, frames: int = 0,
                scale: float = 10.0, solver: str = "exudyn") -> list[Path]:
    """Images of a case: the static state with the pantograph at the window start, or
    (time_s or frames given) of a passage simulated for the purpose, from the case's
    start to the end of its analysis window."""
    if time_s is None and frames == 0:
        return [render_frame(state, static_frame(state, state.case.run.window_m[0]), out, scale)]
    from .simulate import simulate

    passage = plan_passage(state)
    end = state.case.run.window_m[1]
    if frames == 0:  # one image at time_s: run to it and keep only its shape
        end = min(end, passage.start_m + passage.speed_mps * time_s)
        if end <= passage.start_m:
            raise RenderError(f"--time {time_s:g} s: the passage starts at t = 0 s (s = {passage.start_m:g} m)")
        every = (end - passage.start_m) / passage.speed_mps
    else:
        every = _snapshot_interval(state, end, frames)
    run = simulate(state, solver, end_m=end, snapshot_every_s=every, dynamic_spans=None)  # images need it all
    return _render_selection(state, frames_from_snapshots(run.snapshots, run.t, run.force), out,
                             time_s, frames, scale)


# ---------------------------------------------------------------------------- helpers
def _snapshot_interval(state: StaticState, end_m: float, frames: int) -> float:
    """Snapshot spacing [s] that gives about `frames` shapes between start and end_m."""
    dt = state.case.run.dt_s
    duration = (end_m - plan_passage(state).start_m) / (state.case.run.speed_kmh / 3.6)
    return duration if frames <= 1 else max(dt, duration / (frames - 1) * 0.999)


def _render_selection(state, all_frames, out, time_s, frames, scale) -> list[Path]:
    out = Path(out)
    if not all_frames:
        raise RenderError("the run kept no snapshots")
    t = np.array([f.t_s for f in all_frames])
    if frames > 0:
        pick = np.unique(np.round(np.linspace(0, len(all_frames) - 1, frames)).astype(int))
        return [render_frame(state, all_frames[i], out.with_name(f"{out.stem}_{j:03d}{out.suffix or '.png'}"),
                             scale) for j, i in enumerate(pick)]
    if time_s is None:
        s = np.array([f.s_m for f in all_frames])
        i = int(np.argmin(np.abs(s - 0.5 * sum(state.case.run.window_m))))
    else:
        if not t[0] - 1e-9 <= time_s <= t[-1] + 1e-9:
            raise RenderError(f"--time {time_s:g} s is outside the run's snapshots ({t[0]:g}..{t[-1]:g} s)")
        i = int(np.argmin(np.abs(t - time_s)))
    return [render_frame(state, all_frames[i], out, scale)]


def _run_force(run_dir: Path):
    csv = run_dir / "contact_force.csv"
    if not csv.exists():
        return None, None
    data = np.loadtxt(csv, delimiter=",", skiprows=1, usecols=(0, 2))
    return data[:, 0], data[:, 1]


def _scene(state: StaticState, frame: Frame, scale: float, reach_m: float):
    """Graphics of the line near the pantograph; returns (graphics list, camera centre,
    unit vector from the centre towards the eye)."""
    import exudyn.graphics as gr

    mesh, lay, track = state.mesh, state.layout, state.track
    u_static = state.u.reshape(-1, 6)[:, :3]
    pos = mesh.xyz + u_static + scale * (frame.node_u_m - u_static)
    near = np.abs(mesh.node_s_m - frame.s_m) <= reach_m
    g = []
    for chain in mesh.chains:
        nodes = chain.nodes[near[chain.nodes]]
        if len(nodes) < 2:
            continue
        colour = _WIRE_COLOURS[chain.section % len(_WIRE_COLOURS)][0 if chain.kind == CW else 1]
        g.append(_tube(gr, pos[nodes], 0.025, colour))
    for cw, mw in mesh.dropper_nodes:
        if near[cw]:
            g.append(_rod(gr, pos[cw], pos[mw], 0.008, _GREY))
    for site, hinge in zip(mesh.arms, state.arm_hinge):
        if near[site.cw_node]:
            g.append(_rod(gr, pos[site.cw_node], hinge, 0.02, _DARK))
    for p in np.flatnonzero(np.abs(lay.pole_s_m - frame.s_m) <= reach_m):
        foot = track.position(lay.pole_s_m[p]) + 3.2 * lay.pole_dir[p]
        top = foot + np.array([0.0, 0.0, lay.r_mw[p, 2] - foot[2] + 0.6])
        g.append(_rod(gr, foot, top, 0.12, _GREY))
        g.append(_rod(gr, top - [0, 0, 0.5], lay.r_mw[p], 0.04, _GREY))
    g += _track(gr, state, frame.s_m, reach_m)
    centre, A = _pantograph(gr, state, frame, scale, g)
    # from behind and above, on the side away from the nearest masts
    pole_side = lay.pole_dir[int(np.argmin(np.abs(lay.pole_s_m - frame.s_m)))]
    eye = EYE[0] * A[:, 0] + EYE[1] * pole_side + EYE[2] * A[:, 2]
    return g, centre, eye / np.linalg.norm(eye)


def _pantograph(gr, state, frame: Frame, scale: float, g: list):
    """Adds the car, frame and head to g; returns the camera centre and the track frame."""
    pantograph = model_of(state.case.pantograph, state.case.run.speed_kmh)
    r0, A = base_pose(state, pantograph, frame.s_m)
    zeta = A[:, 2]
    z_static = rigid_wire_head_height(state, pantograph, plan_passage(state), frame.s_m)[0]
    z = float((frame.head_m - r0) @ zeta)
    head = r0 + (z_static + scale * (z - z_static)) * zeta
    # the car body up to the roof, a single-arm frame, the head bar with its strip
    body_h = pantograph.roof_height_m - 0.5
    body = _box(gr, r0 - 0.5 * body_h * zeta - 0.5 * A[:, 0], A, (9.0, 2.9, body_h), (0.85, 0.85, 0.88, 1.0))
    knee = 0.5 * (r0 + head) + 0.9 * A[:, 0]
    g += [body, _rod(gr, r0 - 0.8 * A[:, 0], knee, 0.04, _DARK), _rod(gr, knee, head - 0.15 * zeta, 0.03, _DARK),
          _box(gr, head - 0.05 * zeta, A, (0.12, pantograph.strip_length_m, 0.06), _RED)]
    return head + 0.4 * zeta, A


def _track(gr, state, s_m: float, reach_m: float) -> list:
    track = state.track
    s = np.linspace(max(0.0, s_m - reach_m), min(track.length_m, s_m + reach_m), 80)
    half = 0.5 * state.case.track.rail_distance_m
    out = []
    for side in (-half, half):
        pts = np.array([track.pose(si, [0.0, side, 0.0])[0] for si in s])
        out.append(_tube(gr, pts, 0.05, _DARK))
    return out


def _tube(gr, pts: np.ndarray, radius: float, colour) -> dict:
    axes = np.gradient(pts, axis=0)
    axes /= np.linalg.norm(axes, axis=1)[:, None]
    return gr.Tube(points=pts.tolist(), axes=axes.tolist(), radius=radius, color=list(colour), nTiles=6)


def _rod(gr, a, b, radius: float, colour) -> dict:
    a, b = np.asarray(a, float), np.asarray(b, float)
    return gr.Cylinder(pAxis=a.tolist(), vAxis=(b - a).tolist(), radius=radius, color=list(colour), nTiles=8)


def _box(gr, centre, A, size, colour) -> dict:
    box = gr.Brick(centerPoint=[0.0, 0.0, 0.0], size=list(size), color=list(colour))
    return gr.Move(box, np.asarray(centre, float).tolist(), np.asarray(A, float).tolist())


def _quiet(SC) -> None:
    """No solver text, axes or logo in the image (Exudyn 1.13 setting names)."""
    v = SC.visualizationSettings
    v.view0.scene.drawCoordinateSystem = False
    v.view0.scene.drawWorldBasis = False
    v.view0.window.showComputationInfo = False
    v.general.showSolutionInformation = False
    v.general.showSolverInformation = False
    v.general.showSolverTime = False
    v.general.renderWindowString = ""
    v.raytracer.advanced.showText = False


def _camera(SC, centre: np.ndarray, eye_dir: np.ndarray, half_height_m: float) -> None:
    """Look at `centre` from direction `eye_dir`; the raytracer takes the model rotation
    and the centre in camera axes from the renderer state (not from SetModelView)."""
    x = np.cross([0.0, 0.0, 1.0], eye_dir)
    x /= np.linalg.norm(x)
    R = np.array([x, np.cross(eye_dir, x), eye_dir])  # rows: camera right, up, back
    st = SC.renderer.GetState()
    st["modelRotation"] = R.T
    st["centerPoint"] = R @ np.asarray(centre, float)
    st["zoom"] = float(half_height_m)
    st["maxSceneSize"] = 4.0 * half_height_m
    SC.renderer.SetState(st)


def _save(img: np.ndarray, title: str, out: str | Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .output import atomic_save_figure

    h, w = img.shape[:2]
    fig = plt.figure(figsize=(w / 100, h / 100 + 0.4), dpi=100)
    ax = fig.add_axes([0, 0, 1, h / (h + 40)])
    ax.imshow(img)
    ax.axis("off")
    fig.suptitle(title, fontsize=10, y=0.99)
    try:
        return atomic_save_figure(fig, out)
    finally:
        plt.close(fig)
