"""Matplotlib figures (Agg backend, no display needed). Units on every axis."""
from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .catenary.mesh import CW, SW  # noqa: E402
from .catenary.statics import StaticState  # noqa: E402
from .constants import ARM_ANGLE_MAX_DEG, ARM_LATERAL_MIN_N, FMAX_LIMIT_N, STD_LIMIT_FRACTION  # noqa: E402
from .output import atomic_save_figure  # noqa: E402


def _track_coords(state: StaticState, nodes: np.ndarray, u: np.ndarray):
    """Arc length, lateral offset along eta and height along zeta of displaced nodes."""
    s = state.mesh.node_s_m[nodes]
    x = state.mesh.xyz[nodes] + u[6 * nodes[:, None] + np.arange(3)]
    A = state.track.frame(s)
    d = x - state.track.position(s)
    return s, np.einsum("ij,ij->i", d, A[:, :, 1]), np.einsum("ij,ij->i", d, A[:, :, 2])


def plot_elasticity(name: str, spans, path) -> None:
    """Each span's static elasticity e(s) [mm/N] (catenary.elasticity.SpanElasticity), its
    non-uniformity in the title."""
    fig, ax = plt.subplots(figsize=(11, 3.5))
    for sp in spans:
        ax.plot(sp.s_m, sp.e_m_per_N * 1e3, "C0", lw=1)
    inner = spans[1:-1] or spans
    u = max(sp.non_uniformity for sp in inner)
    ax.set_xlabel("s [m]")
    ax.set_ylabel("elasticity [mm/N]")
    ax.set_title(f"{name}: static elasticity of the contact wire (largest non-uniformity of the inner spans {u:.3f})")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_statics(state: StaticState, path) -> None:
    """Plan view (CW lateral position against the strip), elevation, and per-pole support data."""
    fig, ax = plt.subplots(3, 1, figsize=(11, 9), sharex=True)
    half = state.case.pantograph.strip_length_m / 2
    stitch = [c for c in state.mesh.chains if c.kind == SW]
    for chain in state.mesh.chains:
        s, lat, h = _track_coords(state, chain.nodes, state.u)
        if chain.kind == CW:
            ax[0].plot(s, lat * 1000, "C0", lw=1, label="contact wire" if chain.section == 0 else None)
        first = chain.section == 0 and (chain.kind != SW or chain is stitch[0])
        ax[1].plot(s, h, ("C0", "C1", "C4")[chain.kind], lw=1,
                   label=("contact wire", "messenger", "stitch wires")[chain.kind] if first else None)
    for sgn in (1, -1):
        ax[0].axhline(sgn * half * 1000, color="k", ls="--", lw=0.8, label="strip ends" if sgn > 0 else None)
    ax[0].set_ylabel("lateral position\n(left +) [mm]")
    ax[0].set_title(f"{state.case.name}: static state (plan view relative to the track centreline)")
    ax[0].legend(loc="upper right", fontsize=8)
    lay = state.layout
    drop_nodes = state.mesh.dropper_nodes[:, 0]
    s, _, h = _track_coords(state, drop_nodes, state.u)
    ax[1].plot(s, h, ".", ms=3, color="C2", label="CW at droppers")
    ax[1].set_ylabel("height above the\nrunning surface [m]")
    ax[1].legend(loc="center right", fontsize=8)
    ps = np.array([p.s_m for p in state.arms])
    ax[2].bar(ps, [p.f_lat_N for p in state.arms], width=8, color="C0", label="lateral force [N]")
    ax[2].axhline(ARM_LATERAL_MIN_N, color="C0", ls="--", lw=0.8, label=f"{ARM_LATERAL_MIN_N:g} N minimum")
    ax[2].set_ylabel("steady-arm lateral\nforce [N]")
    ax2 = ax[2].twinx()
    ax2.plot(ps, [p.angle_deg for p in state.arms], "o-", color="C3", ms=4, label="arm angle [deg]")
    ax2.axhline(20, color="C3", ls=":", lw=0.8, label="20 deg maximum")
    ax2.set_ylabel("arm angle [deg]", color="C3")
    h1, l1 = ax[2].get_legend_handles_labels()
    h2, l2 = ax2.get_legend_handles_labels()
    ax[2].legend(h1 + h2, l1 + l2, loc="upper right", fontsize=8)
    ax[2].set_xlabel("track position s [m]")
    for a in ax:
        for p in lay.pole_s_m:
            a.axvline(p, color="0.85", lw=0.5, zorder=0)
    fig.tight_layout()
    atomic_save_figure(fig, path, dpi=110)
    plt.close(fig)


def plot_contact_force(run, filtered, summary, path) -> None:
    """Raw and filtered contact force against track position, window and limits drawn;
    a train's pantographs each against its own position (filtered: the list of each
    one's filtered force, or the leading one's alone)."""
    pantographs = run.pantographs
    train = len(pantographs) > 1
    fig, ax = plt.subplots(figsize=(12.5 if train else 11, 4.5))
    filtered = filtered if isinstance(filtered, (list, tuple)) else [filtered]
    for k, (p, ff) in enumerate(zip(pantographs, filtered)):
        who = "" if not train else f"pantograph {k} ({p.offset_m:g} m behind), "
        colour = f"C{k + 4}" if train else "C0"  # C2, C3 draw the window and the limit
        # raw: thin and pale in the pantograph's colour; filtered: its colour, solid
        ax.plot(p.s, p.force, color=colour if train else "0.7", lw=0.5, alpha=0.3 if train else 1.0,
                label=f"{who}raw")
        ax.plot(p.s, ff, color=colour, lw=1.2, label=f"{who}filtered 0-{run.filter_hz:g} Hz")
    a, b = run.window_m
    ax.axvspan(a, b, color="C2", alpha=0.12, label=f"analysis window {a:g}-{b:g} m")
    cf = summary.contact_force_N
    ax.axhline(summary.limits.fmax_N, color="C3", ls="--", lw=0.9, label=f"F_max limit {summary.limits.fmax_N:g} N")
    ax.axhline(cf.mean, color="C0", ls=":", lw=0.9, label=f"F_m = {cf.mean:.1f} N")
    ax.axhline(0.0, color="k", lw=0.5)
    ax.set_xlabel("pantograph position s [m]")
    ax.set_ylabel("contact force [N]")
    ax.set_title(f"{run.case} ({run.solver}, {run.speed_kmh:g} km/h): " + pantograph_statistics_text(summary),
                 fontsize=10)
    # the legend beside the axes, not over the data
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, borderaxespad=0.0)
    fig.tight_layout()
    atomic_save_figure(fig, path, dpi=110)
    plt.close(fig)


def pantograph_statistics_text(summary) -> str:
    """Every pantograph's sigma and maximum, each one that breaks a limit marked (a
    train's; one pantograph's with its contact loss)."""
    def marks(p):
        broken = [m for m, ok in ((f"max > {p.limits.fmax_N:g} N", p.limits.fmax_ok),
                                  (f"sigma > {STD_LIMIT_FRACTION:g} F_m", p.limits.std_ok)) if not ok]
        return f" [BREAKS {', '.join(broken)}]" if broken else ""
    if len(summary.pantographs) <= 1:
        cf = summary.contact_force_N
        return (f"sigma = {cf.std:.1f} N, max {cf.max:.0f} N, loss {summary.contact_loss_percent:.2f} %"
                + marks(summary))
    return "; ".join(f"#{k} sigma {p.contact_force_N.std:.1f} N, max {p.contact_force_N.max:.0f} N{marks(p)}"
                     for k, p in enumerate(summary.pantographs))


MAX_REPORT_PANELS = 12  # more runs than this share one panel


def plot_report_forces(runs, path) -> None:
    """Filtered contact force of several runs against track position, shared axes: a
    panel per run, or for more than MAX_REPORT_PANELS runs (a large sweep) all in one."""
    if len(runs) > MAX_REPORT_PANELS:
        return _plot_report_forces_together(runs, path)
    fig, axes = plt.subplots(len(runs), 1, figsize=(11, 2.4 * len(runs) + 0.6), sharex=True, sharey=True,
                             squeeze=False)
    for ax, r in zip(axes[:, 0], runs):
        s = r["summary"]
        a, b = s.window_m
        followers = r.get("followers", [])
        train = bool(followers)
        ax.plot(r["s"], r["filtered"], lw=0.9, color="C4" if train else "C0",
                label="pantograph 0 (leading)" if train else None)
        for k, (s_k, f_k) in enumerate(followers, start=1):  # a train's others, by their positions
            ax.plot(s_k, f_k, lw=0.9, color=f"C{k + 4}", label=f"pantograph {k} (+{s.pantographs[k].offset_m:g} m)")
        ax.axvspan(a, b, color="C2", alpha=0.12)
        ax.axhline(s.limits.fmax_N, color="C3", ls="--", lw=0.8)
        ax.axhline(s.contact_force_N.mean, color="C4" if train else "C0", ls=":", lw=0.8)
        ax.set_ylabel("force [N]")
        if train:
            ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, borderaxespad=0.0)
            ax.set_title(f"{r['label']} ({s.solver}), in the window (green): " + pantograph_statistics_text(s)
                         + f"; red: {s.limits.fmax_N:g} N limit", fontsize=8)
        else:
            ax.set_title(f"{r['label']} ({s.solver}): F_m {s.contact_force_N.mean:.1f} N, "
                         f"σ {s.contact_force_N.std:.1f} N in the window (green); red: {s.limits.fmax_N:g} N limit",
                         fontsize=9)
    axes[-1, 0].set_xlabel("pantograph position s [m]")
    fig.tight_layout()
    atomic_save_figure(fig, path, dpi=110)
    plt.close(fig)


def _plot_report_forces_together(runs, path) -> None:
    fig, ax = plt.subplots(figsize=(11, 5))
    for r in runs:
        ax.plot(r["s"], r["filtered"], lw=0.5, alpha=0.5)
    s = runs[0]["summary"]
    ax.axvspan(*s.window_m, color="C2", alpha=0.12)
    ax.axhline(s.limits.fmax_N, color="C3", ls="--", lw=0.8)
    ax.set_xlabel("pantograph position s [m]")
    ax.set_ylabel("filtered contact force [N]")
    ax.set_title(f"{len(runs)} runs (the table has each one's statistics); green: the window; "
                 f"red: {s.limits.fmax_N:g} N limit", fontsize=9)
    fig.tight_layout()
    atomic_save_figure(fig, path, dpi=110)
    plt.close(fig)


def plot_report_strip_plan(runs, path) -> None:
    """The strip's plan view: the contact point on the strip against track position (the
    wire's stagger and the strip's sweep)."""
    fig, ax = plt.subplots(figsize=(11, 4))
    for i, r in enumerate(runs):
        ax.plot(r["s"], 1000 * r["lateral"], lw=0.8, color=f"C{i}", label=r["label"])
        st = r["statics"]
        if st:
            ax.plot([p["s_m"] for p in st["poles"]], [1000 * p["stagger_m"] for p in st["poles"]], "o",
                    ms=3, color=f"C{i}")
    ax.axhline(600, color="k", ls="--", lw=0.7)
    ax.axhline(-600, color="k", ls="--", lw=0.7, label="strip ends (1.2 m strip)")
    ax.set_xlabel("pantograph position s [m]")
    ax.set_ylabel("contact point on the strip\n(left +) [mm]")
    ax.set_title("Plan view: the contact wire as the strip sees it (dots: staggers at the poles)")
    if len(runs) <= MAX_REPORT_PANELS:
        ax.legend(fontsize=8, loc="upper right")
    fig.tight_layout()
    atomic_save_figure(fig, path, dpi=110)
    plt.close(fig)


def plot_report_supports(runs, path) -> None:
    """Lateral support force and steady-arm angle per pole, one line per run."""
    fig, ax = plt.subplots(2, 1, figsize=(11, 6), sharex=True)
    for i, r in enumerate(runs):
        poles = sorted(r["statics"]["poles"], key=lambda p: p["s_m"])  # sections in an overlap share poles
        s = [p["s_m"] for p in poles]
        ax[0].plot(s, [p["f_lat_N"] for p in poles], "o-", ms=3, color=f"C{i}", label=r["label"])
        ax[1].plot(s, [p["angle_deg"] for p in poles], "o-", ms=3, color=f"C{i}")
    ax[0].axhline(ARM_LATERAL_MIN_N, color="k", ls="--", lw=0.7, label=f"{ARM_LATERAL_MIN_N:g} N minimum")
    ax[1].axhline(ARM_ANGLE_MAX_DEG, color="k", ls="--", lw=0.7, label=f"{ARM_ANGLE_MAX_DEG:g}° maximum")
    ax[0].set_ylabel("lateral force on\nthe steady arm [N]")
    ax[1].set_ylabel("steady-arm angle [deg]")
    ax[1].set_xlabel("pole position s [m]")
    ax[0].legend(fontsize=8)
    ax[1].legend(fontsize=8)
    fig.tight_layout()
    atomic_save_figure(fig, path, dpi=110)
    plt.close(fig)


def plot_report_wire_forces(runs, path) -> None:
    """Each contact wire's raw force where the strip touches more than one (overlaps),
    with the total filtered force; one panel per run that has several wires."""
    runs = [r for r in runs if r["wire_forces"].shape[1] > 1]
    fig, axes = plt.subplots(len(runs), 1, figsize=(11, 3.2 * len(runs) + 0.4), squeeze=False)
    for ax, r in zip(axes[:, 0], runs):
        wf, s = r["wire_forces"], r["s"]
        both = (wf > 0).sum(axis=1) > 1
        lo, hi = (s[both].min() - 80.0, s[both].max() + 80.0) if both.any() else (s[0], s[-1])
        for i in range(wf.shape[1]):
            ax.plot(s, wf[:, i], lw=0.7, color=f"C{i}", label=f"contact wire of section {i} (raw)")
        ax.plot(s, r["filtered"], color="k", lw=1.1, label="total, filtered 0-20 Hz")
        for name, w in r["windows"].items():
            a, b = w.window_m
            if b > lo and a < hi:
                ax.axvspan(a, b, color="C2", alpha=0.12)
                ax.text(0.5 * (a + b), 0.97, f"{name} window", transform=ax.get_xaxis_transform(),
                        ha="center", va="top", fontsize=8)
        ax.axhline(FMAX_LIMIT_N, color="C3", ls="--", lw=0.8, label=f"{FMAX_LIMIT_N:g} N limit")
        ax.set_xlim(lo, hi)
        view = (s >= lo) & (s <= hi)
        ax.set_ylim(min(0.0, float(wf[view].min())) - 20.0, max(400.0, 1.1 * float(wf[view].max())))
        ax.set_xlabel("pantograph position s [m]")
        ax.set_ylabel("contact force [N]")
        ax.set_title(f"{r['label']}: both wires on the strip over "
                     f"{s[both].min():.0f}-{s[both].max():.0f} m" if both.any() else r["label"], fontsize=9)
        ax.legend(fontsize=8, loc="upper right")
    fig.tight_layout()
    atomic_save_figure(fig, path, dpi=110)
    plt.close(fig)


def plot_statistics_against(points: list[tuple[dict, object]], field: str, path) -> None:
    """F_m, sigma (with 0.3 F_m), the filtered maximum (with 350 N) and the contact loss
    against a numeric varied field, a line per pantograph and per combination of the
    other varied fields' values. points: (the run's varied values by field, its Summary)."""
    groups: dict[tuple, list] = {}
    for values, summary in points:
        others = tuple((f, str(v)) for f, v in values.items() if f != field)
        groups.setdefault(others, []).append((float(values[field]), summary))
    fig, ax = plt.subplots(2, 2, figsize=(11, 6.5), sharex=True)
    for g, (others, group) in enumerate(sorted(groups.items())):
        group.sort(key=lambda p: p[0])
        x = [p[0] for p in group]
        n = max(len(s.pantographs) for _, s in group)
        for k in range(max(n, 1)):
            each = [s.pantographs[k] if len(s.pantographs) > k else s for _, s in group]
            label = ", ".join(f"{f.split('.')[-1]} {v}" for f, v in others)
            label = (label + ", " if label else "") + (f"pantograph {k}" if n > 1 else "")
            style = dict(marker="o", ms=4, color=f"C{(g * max(n, 1) + k) % 10}", label=label.strip(", ") or None)
            ax[0, 0].plot(x, [p.contact_force_N.mean for p in each], **style)
            ax[0, 1].plot(x, [p.contact_force_N.std for p in each], **style)
            ax[0, 1].plot(x, [STD_LIMIT_FRACTION * p.contact_force_N.mean for p in each], ls="--", lw=0.8,
                          color=style["color"])
            ax[1, 0].plot(x, [p.contact_force_N.max for p in each], **style)
            ax[1, 1].plot(x, [p.contact_loss_percent for p in each], **style)
    ax[1, 0].axhline(FMAX_LIMIT_N, color="C3", ls="--", lw=0.8, label=f"{FMAX_LIMIT_N:g} N limit")
    for a, title in zip(ax.ravel(), ("mean F_m [N]", f"σ [N] (dashed: {STD_LIMIT_FRACTION:g} F_m, the limit)",
                                     "filtered maximum [N]", "contact loss [%]")):
        a.set_ylabel(title)
        a.grid(alpha=0.3)
    for a in ax[1]:
        a.set_xlabel(field)
    handles, labels = ax[0, 0].get_legend_handles_labels()
    handles2, labels2 = ax[1, 0].get_legend_handles_labels()
    if labels or labels2:
        fig.legend(handles + handles2[-1:], labels + labels2[-1:], loc="lower center", ncol=4, fontsize=8,
                   frameon=False)
    fig.suptitle(f"The statistics in the window against {field}", fontsize=10)
    fig.tight_layout(rect=(0, 0.07, 1, 0.97))
    atomic_save_figure(fig, path, dpi=110)
    plt.close(fig)


def plot_frequency_responses(curves, path, title: str) -> None:
    """The head's receptance magnitude and phase and its apparent mass against frequency
    (log axes). curves: (label, f_hz, receptance, style) each, style a dict for plot."""
    import math

    fig, ax = plt.subplots(3, 1, figsize=(9, 8.5), sharex=True)
    for label, f, H, style in curves:
        w2 = (2 * math.pi * np.asarray(f)) ** 2
        ax[0].loglog(f, np.abs(H), label=label, **style)
        ax[1].semilogx(f, np.degrees(np.angle(H)), **style)
        ax[2].loglog(f, np.abs(-1.0 / (w2 * H)), **style)
    ax[0].set_ylabel("receptance |X/F| [m/N]")
    ax[1].set_ylabel("phase of X/F [deg]")
    ax[2].set_ylabel("apparent mass |F/a| [kg]")
    ax[2].set_xlabel("frequency [Hz]")
    for a in ax:
        a.grid(alpha=0.3, which="both")
    ax[0].legend(fontsize=8)
    ax[0].set_title(title, fontsize=10)
    fig.tight_layout()
    atomic_save_figure(fig, path, dpi=110)
    plt.close(fig)
