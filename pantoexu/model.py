"""The pipeline from a case to the static state: track -> layout -> mesh -> initialisation.

Example
-------
>>> from pantoexu import load_case, initialise
>>> state = initialise(load_case("tests/data/short_straight.toml"))
>>> bool(state.cw_deviation_m < 1e-3), bool(state.taut.all()), describe(state.case)["dofs"]
(True, True, 2892)
"""
from __future__ import annotations

from dataclasses import asdict

import numpy as np

from .case import Case, check_case, check_installation, check_start
from .case.line_parts import check_irregularity, check_line_parts, check_midpoint_anchor, check_missing_droppers, check_stitch
from .catenary.design_checks import arm_checks, checks_summary
from .catenary.mesh import Mesh, build_mesh
from .catenary.stitch import with_stitch_wires
from .catenary.statics import StaticState
from .catenary.statics import initialise as _initialise
from .layout import Layout, build_layout
from .options import TurbulenceOptions
from .track import Track


def initialise(case: Case, turbulence: TurbulenceOptions = TurbulenceOptions()) -> StaticState:
    """Track, layout, mesh and static initialisation of `case`, which is checked first as a
    case file would be (a Case built or changed in code too: case.check_case);
    `turbulence`: how the turbulent wind's field is sampled."""
    case = check_case(case)
    track, layout, mesh = geometry(case)
    return _initialise(case, track, layout, mesh, turbulence)


def geometry(case: Case) -> tuple[Track, Layout, Mesh]:
    """Track, layout (with the start position checked against its poles) and mesh."""
    track = Track.from_spec(case.track)
    layout = build_layout(case, track)
    first, last = layout.running_poles
    poles = layout.pole_s_m
    check_start(case, float(poles[first]), float(poles[last]), float(poles[first + 1] - poles[first]))
    check_line_parts(case, float(layout.pole_s_m[0]), float(layout.pole_s_m[-1]))
    check_irregularity(case, np.unique(np.concatenate([layout.pole_s_m, layout.dropper_s_m])))
    mesh = build_mesh(case, layout)
    nearest = np.abs(layout.dropper_s_m[:, None] - poles[None, :]).min(axis=1)
    check_stitch(case, poles, {a.pole for a in mesh.arms}, nearest)
    check_midpoint_anchor(case, [(a.pole, a.section) for a in mesh.arms], len(layout.sections))
    mesh = with_stitch_wires(case, layout, mesh)
    check_installation(case, len(mesh.dropper_layout), len(mesh.arms))
    check_missing_droppers(case, len(mesh.dropper_layout))
    return track, layout, mesh


def statics_summary(state: StaticState) -> dict:
    """The content of statics.json (a public format: its keys are kept; new ones are added).
    Per steady arm ("poles", in state.arms' order) its pole number, forces, angle and
    whether it meets the design rules (catenary.design_checks); "arm_checks" sums them up."""
    lay = state.layout
    checks = arm_checks(state)
    return {
        "case": state.case.name,
        "poles": [{"pole": p.pole, "s_m": p.s_m, "stagger_m": p.stagger_m, "f_lat_N": p.f_lat_N, "f_z_N": p.f_z_N,
                   "angle_deg": p.angle_deg, "config": p.config, "f_lat_ok": c["f_lat_ok"], "angle_ok": c["angle_ok"]}
                  for p, c in zip(state.arms, checks)],
        "arm_checks": checks_summary(checks),
        "droppers": [{"span": int(lay.dropper_span[j]), "s_m": float(lay.dropper_s_m[j]),
                      "length_m": float(state.l0_m[d])}
                     for d, j in enumerate(state.mesh.dropper_layout)],
        "max_cw_deviation_m": state.cw_deviation_m,
        "all_droppers_taut": bool(state.taut.all()),
    } | (_wind_summary(state) if state.case.wind.mean_speed_m_per_s > 0 else {})


def _wind_summary(state: StaticState) -> dict:
    """statics.json's wind keys: each span's mid-span blow-out of the contact wire relative
    to the wind-free state, and the largest lateral distance of the running contact wire
    from the pantograph's centreline against the usable half-length of the strip."""
    half = state.case.wind.usable_half_length_m
    return {"wind_blowout_m": [{"span": k, "s_m": s, "lateral_m": e} for k, s, e in state.wind_blowout_m],
            "max_lateral_m": state.max_lateral_m,
            "strip_check": {"usable_half_length_m": half,
                            "status": "ok" if state.max_lateral_m <= half else "exceeded"}}


def describe(case: Case) -> dict:
    """What a case describes, for `pantoexu check` (builds the mesh, no statics)."""
    track, layout, mesh = geometry(case)
    return {
        "case": case.name, "track_length_m": track.length_m, "poles": layout.n_poles,
        "spans": layout.n_spans, "sections": [asdict(s) for s in layout.sections],
        "droppers": layout.n_droppers, "steady_arms": len(mesh.arms), "nodes": mesh.n_nodes,
        "beam_elements": len(mesh.beam_nodes), "dofs": mesh.n_dofs,
        "pantograph_offsets_m": [p.offset_m for p in case.pantographs],
        "running_poles": list(layout.running_poles), "anchored_ends": list(layout.anchored_ends),
    }
