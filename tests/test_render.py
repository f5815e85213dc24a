"""Offscreen images: Exudyn's raytracer, no display needed.

The images are checked for content, not pixels: the wire colours must be present, a
displaced frame must differ from the static one, and bad requests must fail clearly.
"""
import matplotlib.image as mpimg
import numpy as np
import pytest

from pantoexu import initialise, load_case
from pantoexu.cli import main
from pantoexu.render import RenderError, Frame, render_frame, render_run, static_frame
from conftest import ROOT

CASE = ROOT / "tests" / "data" / "short_overlap.toml"


@pytest.fixture(scope="module")
def state():
    return initialise(load_case(CASE))


def _share_of(img, rgb, tol=0.12):
    return float(np.mean(np.all(np.abs(img[:, :, :3] - np.array(rgb)) < tol, axis=2)))


def test_static_image_shows_both_sections(state, tmp_path, monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    out = render_frame(state, static_frame(state, 130.0), tmp_path / "static.png")
    img = mpimg.imread(out)
    assert img.shape[0] > 500 and img.shape[1] > 800
    # section 0's wires are copper, section 1's blue (lit: compare loosely); both in view
    assert _share_of(img, (0.80, 0.45, 0.10), 0.2) > 1e-4
    assert _share_of(img, (0.10, 0.45, 0.80), 0.2) > 1e-4


def test_displacements_change_the_image(state, tmp_path):
    f = static_frame(state, 130.0)
    u = f.node_u_m.copy()
    near = np.abs(state.mesh.node_s_m - 130.0) < 10.0
    u[near, 2] += 0.05  # 5 cm uplift near the pantograph, x10 in the image
    a = mpimg.imread(render_frame(state, f, tmp_path / "a.png"))
    b = mpimg.imread(render_frame(state, Frame(f.t_s, f.s_m, u, f.head_m, f.force_N), tmp_path / "b.png"))
    assert np.mean(np.any(np.abs(a - b) > 0.1, axis=2)) > 1e-3


def test_render_needs_snapshots(tmp_path):
    (tmp_path / "case.toml").write_text(CASE.read_text())
    with pytest.raises(RenderError, match="snapshots.npz is missing"):
        render_run(tmp_path, tmp_path / "x.png")
    assert main(["render", str(tmp_path), "--out", str(tmp_path / "x.png")]) == 2


def _short_case(tmp_path):
    short = tmp_path / "short.toml"
    short.write_text(CASE.read_text().replace("window_m = [55.0, 220.0]", "window_m = [20.0, 40.0]")
                     .replace("[run]", "[run]\nstart_m = 10.0"))
    return short


def test_case_frames_from_the_command_line(tmp_path):
    """A case with --frames simulates its start..window end and images the passage."""
    assert main(["render", str(_short_case(tmp_path)), "--out", str(tmp_path / "seq.png"), "--frames", "2"]) == 0
    assert (tmp_path / "seq_000.png").exists() and (tmp_path / "seq_001.png").exists()


@pytest.mark.slow
def test_run_directory_snapshots_render(tmp_path):
    from pantoexu import simulate
    from pantoexu.results import read_snapshots, write_run

    short = _short_case(tmp_path)
    st = initialise(load_case(short))
    run = simulate(st, end_m=40.0, snapshot_every_s=0.05)
    run_dir = tmp_path / "run"
    write_run(run, run_dir)
    (run_dir / "case.toml").write_text(short.read_text())
    snaps = read_snapshots(run_dir / "snapshots.npz")
    assert len(snaps.t) == 8 and snaps.node_u_m.shape == (8, st.mesh.n_nodes, 3)
    assert np.allclose(snaps.t, np.arange(8) * 0.05, atol=1e-9)
    [img] = render_run(run_dir, tmp_path / "mid.png", time_s=0.2)
    assert img.exists()
    assert main(["render", str(run_dir), "--out", str(tmp_path / "late.png"), "--time", "99"]) == 2


def test_case_image_at_a_time_runs_only_to_it(tmp_path):
    from pantoexu.render import render_case

    st = initialise(load_case(_short_case(tmp_path)))
    [img] = render_case(st, tmp_path / "t.png", time_s=0.1)
    assert img.exists()
    with pytest.raises(RenderError, match="outside the run's snapshots"):
        render_case(st, tmp_path / "late.png", time_s=5.0)  # past the window's end (40 m)
