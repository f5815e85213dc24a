"""A pantograph's frequency response and the chain identified from a measured one
(`pantoexu pantograph frf` and `fit`; pantoexu.pantographs.frf, .identify)."""
import csv
import json

import numpy as np
import pytest

from pantoexu.cli import main
from pantoexu.pantographs.frf import apparent_mass, read_response
from pantoexu.pantographs.identify import chain_response

STRAIGHT = "cases/curve_insertion/straight.toml"
TRUE = ([6.0, 9.0, 7.5], [160.0, 15500.0, 7000.0], [100.0, 0.1, 45.0])  # the benchmark's pantograph


def test_the_frf_command_writes_the_models_response(tmp_path, capsys):
    """frf.csv holds the model's receptance (read back within the file's nine digits) and
    apparent mass; above its modes the apparent mass tends to the head's 7.5 kg."""
    assert main(["pantograph", "frf", STRAIGHT, "--out", str(tmp_path)]) == 0
    r = read_response(tmp_path / "frf.csv")
    assert len(r.f_hz) == 400 and r.f_hz[0] == pytest.approx(0.1) and r.f_hz[-1] == pytest.approx(20.0)
    assert np.allclose(r.receptance, chain_response(r.f_hz, *TRUE), rtol=1e-7)
    assert 7.0 < abs(apparent_mass(r.f_hz, r.receptance)[-1]) < 8.0
    assert (tmp_path / "frf.png").stat().st_size > 10000


def test_a_noisy_measurement_gives_back_the_chain(tmp_path, capsys):
    """The benchmark pantograph's response with 2 % complex noise, as magnitude and phase:
    the three-stage fit gives back its masses and stiffnesses within 5 % and its response
    within 2 % (c2 = 0.1 N s/m leaves no mark in the response: not checked)."""
    f = np.geomspace(0.1, 20.0, 300)
    rng = np.random.default_rng(7)
    H = chain_response(f, *TRUE)
    noisy = H * (1 + 0.02 * (rng.normal(size=f.size) + 1j * rng.normal(size=f.size)) / np.sqrt(2))
    path = tmp_path / "measured.csv"
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["f_hz", "receptance_abs_m_per_N", "receptance_phase_deg"])
        w.writerows(zip(f, np.abs(noisy), np.degrees(np.angle(noisy))))
    assert main(["pantograph", "fit", str(path), "--stages", "3", "--out", str(tmp_path / "fit")]) == 0
    fit = json.loads((tmp_path / "fit" / "fit.json").read_text())
    m = [s["mass_kg"] for s in fit["stages"]]
    k = [s["stiffness_N_per_m"] for s in fit["stages"]]
    c = [s["damping_Ns_per_m"] for s in fit["stages"]]
    assert np.allclose(m, TRUE[0], rtol=0.05) and np.allclose(k, TRUE[1], rtol=0.05)
    assert np.abs(chain_response(f, m, k, c) / H - 1).max() < 0.02
    from pantoexu.case import load_case  # the block it wrote reads as a case's, once the rest is given
    block = (tmp_path / "fit" / "pantograph.toml").read_text()
    assert "# static_force_N = ..." in block and block.count("[[pantograph.stages]]") == 3
    case = (tmp_path / "case.toml")
    text = open("tests/data/short_straight.toml").read()
    start, end = text.index("[pantograph]"), text.index("[contact]")
    case.write_text(text[:start] + block.replace("# static_force_N = ...", "static_force_N = 169.0 #")
                    .replace("# strip_length_m = ...", "strip_length_m = 1.2 #")
                    .replace("# roof_height_m = ...", "roof_height_m = 4.05 #") + "\n" + text[end:])
    stages = load_case(case).pantograph.stages
    assert [s.mass_kg for s in stages] == pytest.approx(m, rel=1e-5)


@pytest.mark.parametrize("argv, code, says", [
    (["pantograph", "fit", "README.md", "--stages", "3"], 2, "not a frequency response"),
    (["pantograph", "fit", "{frf}", "--stages", "6"], 2, "--stages 6: 1-5 stages"),
    (["pantograph", "fit", "{frf}", "--stages", "1"], 3, "the 1-stage fit did not reach the response"),
    (["pantograph", "frf", STRAIGHT, "--band", "20", "0.1"], 2, "--band 20 0.1"),
    (["pantograph", "frf", STRAIGHT, "--pantograph", "2"], 2, "--pantograph 2: the case has 1 pantograph(s)"),
])
def test_bad_input_and_a_fit_that_fails_are_one_line(tmp_path, capsys, argv, code, says):
    assert main(["pantograph", "frf", STRAIGHT, "--out", str(tmp_path / "frf")]) == 0
    capsys.readouterr()
    argv = [a.format(frf=tmp_path / "frf" / "frf.csv") for a in argv] + ["--out", str(tmp_path / "o")]
    assert main(argv) == code
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and says in err, err
