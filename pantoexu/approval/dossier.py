"""The dossier of an approval study: DIR/report.html, one self-contained file (figures
embedded as PNG data, no script or style from the network) that an assessor reads in
any browser: the verdict, each criterion per speed and arrangement with its margin and
spread, F_m and sigma against speed with the criteria's lines, each speed's contact force,
the installed line (steady arms, elasticity, blow-out), what was not verified, and the
case in full with pantoexu's version, the case's hash and the command that reproduces it.

A study that is not complete (jobs interrupted or not run) says so at the top.
"""
from __future__ import annotations

import base64
import hashlib
import html
import io
import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .criteria import criteria_table  # noqa: E402

# the page checks itself when it loads: a script error or an image that does not decode
# is written into <body data-page-errors>, which the headless-browser test reads
SELF_CHECK = """<script>
window.pageErrors = [];
window.addEventListener('error', function (e) { window.pageErrors.push(String(e.message || e)); });
window.addEventListener('load', function () {
  var bad = Array.prototype.filter.call(document.images, function (im) { return !(im.complete && im.naturalWidth > 0); });
  if (bad.length) window.pageErrors.push(bad.length + ' image(s) did not load');
  document.body.setAttribute('data-page-errors', window.pageErrors.join('; ') || 'none');
});
</script>"""
STYLE = """<style>
body { font-family: sans-serif; max-width: 1100px; margin: 2em auto; color: #222; }
table { border-collapse: collapse; margin: 0.5em 0 1.5em; font-size: 0.9em; }
td, th { border: 1px solid #bbb; padding: 3px 8px; text-align: right; }
th { background: #eee; } td.l, th.l { text-align: left; }
.ok { color: #176117; } .fail { color: #b00; font-weight: bold; }
.banner { padding: 0.8em; border: 2px solid #b00; background: #fee; }
pre { background: #f6f6f6; padding: 0.8em; overflow-x: auto; font-size: 0.8em; }
img { max-width: 100%; }
</style>"""


def _png(fig) -> str:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90)
    plt.close(fig)
    return f'<img alt="figure" src="data:image/png;base64,{base64.b64encode(buf.getvalue()).decode()}">'


def _e(x) -> str:
    return html.escape(str(x))


def write_dossier(out: Path, study, planned, v: dict, command: str) -> Path:
    """Write out/report.html from the study's verdict and its runs' files."""
    from ..output import atomic_write_text

    case_toml = _case_toml(planned, v)
    parts = [f"<h1>Approval study: {_e(v['case'])}</h1>", _banner(v), _header(v, case_toml, command),
             "<h2>Verdict</h2>", _verdict_table(v), "<h2>Mean force and standard deviation against speed</h2>",
             _png(_force_figure(v)), _spreads(v), "<h2>Each speed</h2>", _per_speed(v, planned, out),
             "<h2>The installed line</h2>", _installed(planned, out), "<h2>What was not verified</h2>",
             _not_verified(), "<h2>The case</h2>", f"<pre>{_e(case_toml)}</pre>"]
    page = ("<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'><title>pantoexu approval: "
            f"{_e(v['case'])}</title>{STYLE}{SELF_CHECK}</head><body>" + "\n".join(parts) + "</body></html>")
    return atomic_write_text(out / "report.html", page)


def _case_toml(planned, v) -> str:
    from ..output import toml_text

    nominal = next((job for job, _, arr in planned if arr == "1 pantograph"), planned[0][0])
    return toml_text(nominal.data)


def _banner(v: dict) -> str:
    if v["complete"]:
        return ""
    return ("<p class='banner'>This study is <b>incomplete</b>: some of its jobs were interrupted or not run. "
            "Run the same command again to finish it; the verdict below covers the finished runs only.</p>")


def _header(v: dict, case_toml: str, command: str) -> str:
    from .. import __version__

    digest = hashlib.sha256(case_toml.encode()).hexdigest()[:16]
    ok = v["max_speed_kmh"] is not None and all(e["ok"] for e in v["speeds"])
    return (f"<p class='{'ok' if ok else 'fail'}'><b>{_e(v['answer'])}</b></p>"
            f"<p>System {_e(v['system'])}; free space for the steady arms' uplift {v['free_space_m']:g} m; "
            f"{v['jobs']} runs. pantoexu {_e(__version__)}; the case's SHA-256 {digest}…; reproduce with "
            f"<code>{_e(command)}</code>.</p>")


def _verdict_table(v: dict) -> str:
    rows = ["<table><tr><th>speed [km/h]</th><th class='l'>arrangement</th><th class='l'>pantograph</th>"
            "<th class='l'>criterion</th><th>value</th><th>limit</th><th>margin</th><th>spread</th><th>runs</th>"
            "<th class='l'>verdict</th></tr>"]
    for e in v["speeds"]:
        for f in e["failed_runs"]:
            rows.append(f"<tr><td>{e['speed_kmh']:g}</td><td class='l'>{_e(e['arrangement'])}</td><td></td>"
                        f"<td class='l' colspan='6'>run {_e(f['name'])} {_e(f['status'])}: {_e(f['message'])}</td>"
                        "<td class='l fail'>fails</td></tr>")
        for c in e["criteria"]:
            mark = "ok" if c["ok"] else "fail"
            rows.append(f"<tr><td>{e['speed_kmh']:g}</td><td class='l'>{_e(e['arrangement'])}</td>"
                        f"<td class='l'>{_e(c['pantograph'])}</td><td class='l'>{_e(c['name'])}"
                        f"{'' if c['verified'] else ' *'}</td><td>{c['value']:.4g}</td><td>{c['limit']:.4g}</td>"
                        f"<td>{c['margin']:.3g}</td><td>{c['spread'][0]:.4g}–{c['spread'][1]:.4g}</td>"
                        f"<td>{c['runs']}</td><td class='l {mark}'>{'passes' if c['ok'] else 'fails'}</td></tr>")
    return "\n".join(rows) + "</table><p>* the criterion's value is not verified against its clause here.</p>"


def _force_figure(v: dict):
    fig, ax = plt.subplots(1, 2, figsize=(11, 3.8))
    series: dict[tuple, list] = {}
    for e in v["speeds"]:
        for c in e["criteria"]:
            if c["name"] in ("mean force, upper", "standard deviation"):
                series.setdefault((e["arrangement"], c["pantograph"], c["name"]), []).append(
                    (e["speed_kmh"], c["value"], c["limit"]))
    for (arr, who, name), pts in sorted(series.items()):
        s, val, lim = np.array(pts).T
        k = 0 if name.startswith("mean") else 1
        ax[k].plot(s, val, "o-", label=f"{arr}, {who}")
        if name.startswith("mean"):
            ax[k].plot(s, lim, "k--", lw=0.8)
        else:
            ax[k].plot(s, lim, ":", lw=0.8, color=ax[k].lines[-1].get_color())
    v_s = np.array(sorted({e["speed_kmh"] for e in v["speeds"]}))
    ax[0].plot(v_s, 0.00047 * v_s**2 + 60, "k:", lw=0.8, label="EN 50367 lower curve")
    ax[0].set_title("F_m (dashed: 0.00097 v² + 70 N)")
    ax[1].set_title("σ (dotted: 0.3 F_m)")
    for a in ax:
        a.set_xlabel("speed [km/h]")
        a.set_ylabel("[N]")
        a.grid(alpha=0.3)
        a.legend(fontsize=7)
    fig.tight_layout()
    return fig


def _spreads(v: dict) -> str:
    """With several runs per speed (tolerance samples, wind seeds): σ and the maximum's
    range over them against speed, per arrangement and pantograph."""
    if not any(c["runs"] > 1 for e in v["speeds"] for c in e["criteria"]):
        return "<p>One run per speed and arrangement: no tolerance or wind spread.</p>"
    fig, ax = plt.subplots(1, 2, figsize=(11, 3.6))
    for k, name in enumerate(("standard deviation", "filtered maximum")):
        series: dict[tuple, list] = {}
        for e in v["speeds"]:
            for c in e["criteria"]:
                if c["name"] == name:
                    series.setdefault((e["arrangement"], c["pantograph"]), []).append((e["speed_kmh"], *c["spread"]))
        for (arr, who), pts in sorted(series.items()):
            sp, lo, hi = np.array(pts).T
            ax[k].fill_between(sp, lo, hi, alpha=0.3, label=f"{arr}, {who}")
            ax[k].plot(sp, hi, lw=0.8)
        ax[k].set_title(f"{name}: range over the samples and seeds [N]")
        ax[k].set_xlabel("speed [km/h]")
        ax[k].grid(alpha=0.3)
        ax[k].legend(fontsize=7)
    fig.tight_layout()
    return "<h2>Spread over the tolerance samples and wind seeds</h2>" + _png(fig)


def _per_speed(v: dict, planned, out: Path) -> str:
    """The nominal run's contact force at each speed and arrangement, and its strip sweep."""
    parts = []
    nominal = {}
    for job, speed, arr in planned:
        key = (speed, arr)
        if key not in nominal and job.sample in (None, "nominal"):
            nominal[key] = out / "runs" / job.name
    for arr in sorted({a for _, a in nominal}):
        fig, ax = plt.subplots(figsize=(11, 3.2))
        rows = ["<table><tr><th>speed [km/h]</th><th>F_m [N]</th><th>σ [N]</th><th>max [N]</th><th>min [N]</th>"
                "<th>loss [%]</th><th>strip sweep [mm]</th><th>largest uplift [mm]</th></tr>"]
        for (speed, a), d in sorted(nominal.items()):
            if a != arr or not (d / "contact_force.csv").exists():
                continue
            csv = np.genfromtxt(d / "contact_force.csv", delimiter=",", names=True)
            ax.plot(csv["s_m"], csv["force_filtered_N"], lw=0.7, label=f"{speed:g} km/h")
            s = json.loads((d / "summary.json").read_text())
            cf = s["contact_force_N"]
            up = max((u["uplift_m"] for u in s["steady_arm_uplift_m"]), default=0.0)
            rows.append(f"<tr><td>{speed:g}</td><td>{cf['mean']:.1f}</td><td>{cf['std']:.1f}</td>"
                        f"<td>{cf['max']:.1f}</td><td>{cf['min']:.1f}</td><td>{s['contact_loss_percent']:.2f}</td>"
                        f"<td>{1e3 * s['strip_sweep_m']['min']:.0f} / {1e3 * s['strip_sweep_m']['max']:.0f}</td>"
                        f"<td>{1e3 * up:.1f}</td></tr>")
        ax.set_xlabel("s [m] (leading pantograph)")
        ax.set_ylabel("filtered force [N]")
        ax.set_title(f"{arr}: the nominal line's contact force")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, ncol=4)
        fig.tight_layout()
        parts += [f"<h3>{_e(arr)}</h3>", _png(fig), "\n".join(rows) + "</table>"]
    return "\n".join(parts)


def _installed(planned, out: Path) -> str:
    """The steady arms and the wind's blow-out from the nominal run's statics.json, and the
    line's elasticity."""
    from ..catenary.elasticity import elasticity
    from ..model import initialise

    job = planned[0][0]
    st_file = out / "runs" / job.name / "statics.json"
    parts = []
    if st_file.exists():
        st = json.loads(st_file.read_text())
        rows = ["<table><tr><th>pole</th><th>s [m]</th><th>stagger [mm]</th><th>f_lat [N]</th><th>angle [°]</th>"
                "<th class='l'>checks</th></tr>"]
        for p in st["poles"]:
            ok = p["f_lat_ok"] and p["angle_ok"]
            rows.append(f"<tr><td>{p['pole']}</td><td>{p['s_m']:.1f}</td><td>{1e3 * p['stagger_m']:.0f}</td>"
                        f"<td>{p['f_lat_N']:.1f}</td><td>{p['angle_deg']:.1f}</td>"
                        f"<td class='l {'ok' if ok else 'fail'}'>{'ok' if ok else 'breaks a design rule'}</td></tr>")
        parts.append("\n".join(rows) + "</table>")
        if "wind_blowout_m" in st:
            parts.append(f"<p>At the design wind the running contact wire is at most {1e3 * st['max_lateral_m']:.0f} mm "
                         f"from the track's centreline (usable half-length "
                         f"{1e3 * st['strip_check']['usable_half_length_m']:.0f} mm: {st['strip_check']['status']}).</p>")
    spans = elasticity(initialise(job.case))
    fig, ax = plt.subplots(figsize=(11, 2.8))
    for sp in spans:
        ax.plot(sp.s_m, sp.e_m_per_N * 1e3, "C0", lw=0.9)
    inner = spans[1:-1] or spans
    ax.set_title(f"static elasticity; non-uniformity of the inner spans {min(s.non_uniformity for s in inner):.3f}–"
                 f"{max(s.non_uniformity for s in inner):.3f}")
    ax.set_xlabel("s [m]")
    ax.set_ylabel("[mm/N]")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    parts.append(_png(fig))
    return "\n".join(parts)


def _not_verified() -> str:
    rows = ["<table><tr><th class='l'>criterion</th><th class='l'>source</th><th class='l'>note</th></tr>"]
    for c in criteria_table():
        if not c.verified:
            rows.append(f"<tr><td class='l'>{_e(c.name)}</td><td class='l'>{_e(c.source)}</td>"
                        f"<td class='l'>{_e(c.note)}</td></tr>")
    return ("<p>The criteria's values come from method.md 13; their clauses could not be read here. Also not "
            "judged: the limits below 200 km/h and for DC lines, and the arcing itself (contact loss stands in for it)."
            "</p>" + "\n".join(rows) + "</table>")
