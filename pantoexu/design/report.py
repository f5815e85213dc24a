"""What `pantoexu design` writes: design.md (per pole its position, stagger, lateral force,
arm angle and blow-out; per candidate its statics and run; what bound each choice),
design.png, and rule.md (the rule a catenary implies, beside method.md 6's tables)."""
from __future__ import annotations

import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def design_figure(best, track, path) -> None:
    c = best.candidate
    fig, ax = plt.subplots(2, 1, figsize=(11, 5.5), sharex=True)
    ax[0].plot(c.pole_s_m, c.stagger_m * 1000, "o-", ms=4)
    ax[0].axhline(0, color="k", lw=0.5)
    ax[0].set_ylabel("stagger, left + [mm]")
    ax[0].set_title(f"{best.case.name}: {len(c.pole_s_m)} poles, spans {c.spans_m.min():.0f}-{c.spans_m.max():.0f} m")
    s = [a["s_m"] for a in best.arms]
    ax[1].bar(s, [a["f_lat_N"] for a in best.arms], width=8, label="lateral force (statics) [N]")
    ax[1].plot(c.pole_s_m[1:-1], np.abs(c.pull_N[1:-1]), "k.", label="closed form [N]")
    ax[1].axhline(80, color="C3", ls="--", lw=0.8, label="80 N")
    ax2 = ax[1].twinx()
    ax2.plot(s, [a["angle_deg"] for a in best.arms], "C3o", ms=3)
    ax2.set_ylabel("arm angle [deg]", color="C3")
    ax[1].set_xlabel("s [m]")
    ax[1].legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def design_markdown(case, best, checked, limits, wind, speed, search_s, static_only) -> str:
    c = best.candidate
    lines = [f"# Layout designed for {case.name}", "",
             f"{len(c.pole_s_m)} poles, spans {c.spans_m.min():.1f}-{c.spans_m.max():.1f} m, staggers within "
             f"+-{limits.max_stagger_m * 1000:.0f} mm; design wind {wind:g} m/s; the search took {search_s:.1f} s. "
             f"Criteria: every arm >= {limits.f_lat_min_N:g} N (the closed forms asked {limits.pull_N:g} N) and at "
             f"most {limits.angle_max_deg:g} deg (the statics), the wire within +-{limits.usable_half_length_m:g} m "
             f"under the wind, a sweep of >= {limits.min_sweep_m:g} m per span, spans "
             f"{limits.min_span_m:g}-{limits.max_span_m:g} m. `layout.toml` is the case.", "",
             "## The poles", "",
             "| pole | s [m] | span after [m] | span bound by | stagger, outside + [mm] | pull (closed form) [N] | "
             "f_lat (statics) [N] | angle [deg] |", "|---|---|---|---|---|---|---|---|"]
    arms = {a["pole"]: a for a in best.arms}
    spans = list(c.spans_m) + [float("nan")]
    bound = list(c.bound_by) + [""]
    b_mm = _outside_mm(best)
    for i, (s, span, why, b, f) in enumerate(zip(c.pole_s_m, spans, bound, b_mm, c.pull_N)):
        a = arms.get(i)
        limit = f" ({c.limits.max_span_m:g} m)" if why == "the span limit" else ""
        lines.append(f"| {i} | {s:.1f} | {'' if math.isnan(span) else f'{span:.1f}'} | {why}{limit} | {b:+.0f} | {abs(f):.0f} | "
                     + (f"{a['f_lat_N']:.0f} | {a['angle_deg']:.1f} |" if a else "anchor | |"))
    if best.max_lateral_m is not None:
        lines += ["", f"Under the design wind the running wire is at most {best.max_lateral_m * 1000:.0f} mm from the "
                      f"track's centreline (usable {limits.usable_half_length_m * 1000:.0f} mm)."]
    lines += ["", "## The candidates", "", "| candidate | poles | least margin (closed form) [N] | statics | "
              + ("run at %g km/h: F_m, σ, max [N], loss [%%] | approval criteria |" % speed if not static_only else "|"),
              "|---|---|---|---|" + ("---|---|" if not static_only else "")]
    for j, ch in enumerate(checked):
        row = f"| {j} | {len(ch.candidate.pole_s_m)} | {ch.candidate.margin_N:.0f} | {'ok' if ch.ok or ch.summary else ch.why} |"
        if not static_only:
            if ch.summary:
                cf = ch.summary["contact_force_N"]
                fails = [x["name"] for x in ch.judged["criteria"] if not x["ok"]] if ch.judged else []
                row += (f" {cf['mean']:.1f}, {cf['std']:.1f}, {cf['max']:.1f}, {ch.summary['contact_loss_percent']:.2f} | "
                        + ("all met" if not fails else "fails: " + ", ".join(fails)) + " |")
            else:
                row += f" {ch.why} | |"
        lines.append(row)
    lines += ["", "What bound the choices: the number of poles by the longest span the limits allow at each pole "
              "(the spans then evened out: the span limit in the table is the evened one); each stagger by the largest margin in the pull at the pole before it "
              "and the best the next pole can still have; the arms' angle from the closed form's weight on the "
              "registration, checked by the statics (as is the wind's load on the registrations). Not modelled in the "
              "search: overlaps and tension sections (one section from the first pole to the track's end)."]
    return "\n".join(lines) + "\n"


def _outside_mm(best) -> list[float]:
    """The staggers as the case gives them (outside of the curve positive), per pole."""
    cat = best.case.catenary
    out = []
    for i in range(len(best.candidate.pole_s_m)):
        rng = [st for st in cat.staggers if st.from_pole <= i][-1]
        out.append(rng.b1_mm)
    return out


def rule_markdown(case, radii, rows, limits, wind) -> str:
    from ..rules import rule_row

    lines = [f"# The design rule of {case.name}'s catenary", "",
             f"T_cw {case.catenary.contact_wire.tension_N:g} N, T_mw {case.catenary.messenger_wire.tension_N:g} N; "
             f"design wind {wind:g} m/s; spans up to {limits.max_span_m:g} m, staggers within "
             f"+-{limits.max_stagger_m * 1000:.0f} mm, a sweep of >= {limits.min_sweep_m * 1000:.0f} mm, arms >= "
             f"{limits.f_lat_min_N:g} N (+{limits.pull_margin_N:g} N margin). Beside it method.md 6's tables A, B, C "
             f"(160, 200, 300 km/h).", "",
             "| radius [m] | span [m] | b1 [mm] | b2 [mm] | margin [N] | bound by | A: l, b1, b2 | B: l, b1, b2 | "
             "C: l, b1, b2 |", "|---|---|---|---|---|---|---|---|---|"]
    for r, row in zip(radii, rows):
        tables = []
        for name in ("A", "B", "C"):
            t = rule_row(name, r)
            tables.append(f"{t.span_max_m:g}, {t.b1_mm:+g}, {t.b2_mm:+g}")
        label = "∞" if math.isinf(r) else f"{r:g}"
        if row is None:
            lines.append(f"| {label} | none | | | | | " + " | ".join(tables) + " |")
        else:
            lines.append(f"| {label} | {row.span_m:g} | {row.b1_m * 1000:+.0f} | {row.b2_m * 1000:+.0f} | "
                         f"{row.margin_N:.0f} | {row.binding} | " + " | ".join(tables) + " |")
    return "\n".join(lines) + "\n"
