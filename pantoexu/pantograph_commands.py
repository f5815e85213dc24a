"""`pantoexu pantograph`: a case's pantograph's frequency response, and a chain identified
from a measured one.

    pantoexu pantograph frf CASE --out DIR [--band 0.1 20] [--pantograph K]
    pantoexu pantograph fit FRF.csv --stages N --out DIR

frf writes DIR/frf.csv (pantographs.frf's columns: receptance and apparent mass, complex
and as magnitude and phase) and DIR/frf.png. fit reads such a file (or any with f_hz and
one pair of response columns), identifies an N-stage chain (pantographs.identify) and
writes DIR/pantograph.toml (the [pantograph] block it found: its stages; the static force,
strip and roof height are not in a response and are left for you to give), DIR/fit.json
(the stages, the rms error, how many starts reached it) and DIR/fit.png (the measurement
and the fit).
"""
from __future__ import annotations

import math

from .case.schema import MAX_STAGES
from .errors import UsageError
from .output import atomic_write_json, atomic_write_text, output_folder


def frf_command(args) -> int:
    from .case import load_case
    from .pantographs import model_of
    from .pantographs.frf import response_of, response_text
    from .plots import plot_frequency_responses

    case = load_case(args.case)
    if not 0 < args.band[0] < args.band[1] or args.points < 10:
        raise UsageError(f"--band {args.band[0]:g} {args.band[1]:g} --points {args.points}: a band LOW < HIGH, both "
                         f"> 0 Hz, and at least 10 points")
    if not 0 <= args.pantograph < len(case.pantographs):
        raise UsageError(f"--pantograph {args.pantograph}: the case has {len(case.pantographs)} pantograph(s), "
                         f"0-{len(case.pantographs) - 1}")
    out = output_folder(args.out)
    response = response_of(model_of(case.pantographs[args.pantograph]), tuple(args.band), args.points)
    atomic_write_text(out / "frf.csv", response_text(response))
    plot_frequency_responses([("model", response.f_hz, response.receptance, {"color": "C0"})], out / "frf.png",
                             f"{case.name}: the head's frequency response, base fixed")
    print(f"wrote {out / 'frf.csv'} and {out / 'frf.png'} ({len(response.f_hz)} frequencies, "
          f"{args.band[0]:g}-{args.band[1]:g} Hz)")
    return 0


def fit_command(args) -> int:
    from .pantographs.frf import read_response
    from .pantographs.identify import chain_response, fit_chain
    from .plots import plot_frequency_responses

    if not 1 <= args.stages <= MAX_STAGES:
        raise UsageError(f"--stages {args.stages}: 1-{MAX_STAGES} stages")
    response = read_response(args.frf)
    out = output_folder(args.out)
    fit = fit_chain(response, args.stages)
    atomic_write_text(out / "pantograph.toml", pantograph_block(fit.stages(), args.frf, fit.rms_error))
    atomic_write_json(out / "fit.json", {"stages": [{"mass_kg": m, "stiffness_N_per_m": k, "damping_Ns_per_m": c}
                                                    for m, k, c in fit.stages()],
                                         "rms_error": fit.rms_error, "starts_reaching_it": fit.starts,
                                         "frequencies": len(response.f_hz),
                                         "band_hz": [float(response.f_hz[0]), float(response.f_hz[-1])]})
    model = chain_response(response.f_hz, fit.masses_kg, fit.stiffness_N_per_m, fit.damping_Ns_per_m)
    plot_frequency_responses([("measured", response.f_hz, response.receptance, {"color": "0.5", "marker": ".",
                                                                                "ls": "none", "ms": 3}),
                              (f"fitted, {args.stages} stages", response.f_hz, model, {"color": "C3"})],
                             out / "fit.png", f"{args.frf}: rms error {100 * fit.rms_error:.2f} %")
    print(f"{args.stages}-stage chain, rms error {100 * fit.rms_error:.2f} %: " + "; ".join(
        f"m {m:.3g} kg, k {k:.4g} N/m, c {c:.3g} N s/m" for m, k, c in fit.stages()))
    print(f"wrote {out / 'pantograph.toml'}, fit.json and fit.png")
    return 0


def pantograph_block(stages, source: str, rms_error: float) -> str:
    """The [pantograph] block of an identified chain, as a case file takes it."""
    lines = [f"# identified from {source} by `pantoexu pantograph fit` (rms error {100 * rms_error:.2f} %)",
             "# static_force_N, strip_length_m and roof_height_m are not in a frequency response: give them",
             "[pantograph]", "# static_force_N = ...   [N]: the force against a rigid wire (or tune it: pantoexu tune)",
             "# strip_length_m = ...   [m]", "# roof_height_m = ...    [m]: the base above the rails"]
    for m, k, c in stages:
        lines += ["", "[[pantograph.stages]]", f"mass_kg = {_g(m)}", f"stiffness_N_per_m = {_g(k)}",
                  f"damping_Ns_per_m = {_g(c)}"]
    return "\n".join(lines) + "\n"


def _g(x: float) -> str:
    """A number as TOML takes it (a float, six significant digits)."""
    text = f"{x:.6g}"
    return text if any(ch in text for ch in ".en") or not math.isfinite(x) else text + ".0"


def add_to(sub) -> None:
    """The `pantograph` command and its two subcommands on the CLI's subparsers."""
    p = sub.add_parser("pantograph", help="a pantograph's frequency response, or a chain fitted to a measured one")
    ps = p.add_subparsers(dest="pantograph_command", required=True)
    f = ps.add_parser("frf", help="the head's frequency response of a case's pantograph (CSV and figure)")
    f.add_argument("case")
    f.add_argument("--out", required=True, help="output folder")
    f.add_argument("--band", nargs=2, type=float, default=[0.1, 20.0], metavar=("LOW", "HIGH"),
                   help="frequency band [Hz] (default 0.1 20)")
    f.add_argument("--points", type=int, default=400, help="frequencies, log-spaced (default 400)")
    f.add_argument("--pantograph", type=int, default=0, help="which of a train's pantographs (default 0)")
    f.set_defaults(func=frf_command)
    t = ps.add_parser("fit", help="identify a chain of N stages from a measured frequency response")
    t.add_argument("frf", metavar="FRF.csv")
    t.add_argument("--stages", type=int, required=True, help="the chain's stages (1-5)")
    t.add_argument("--out", required=True, help="output folder")
    t.set_defaults(func=fit_command)
