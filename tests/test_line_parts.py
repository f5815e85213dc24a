"""What a line carries (catenary.line_parts): point masses and insulators, worn contact
wire, broken droppers and a height irregularity — in the statics and both solvers."""
import numpy as np
import pytest

from conftest import ROOT

SHORT = ROOT / "tests" / "data" / "short_straight.toml"


def case_with(**fields):
    from dataclasses import replace

    from pantoexu.case import check_case, load_case

    case = load_case(SHORT)
    return check_case(replace(case, catenary=replace(case.catenary, **fields)))


def vertical_mass(state) -> float:
    """e_z^T M e_z of the wires' assembly (beams, clamps, droppers, what they carry): the
    mass moving with a unit vertical translation of every node [kg] (the steady arms'
    share, which turns with their static direction, left out)."""
    from pantoexu.catenary.assemble import assemble_wires

    M = assemble_wires(state.case, state.mesh).M
    e = np.zeros(M.shape[0])
    e[2::6] = 1.0
    return float(e @ (M @ e))


def cw_z(state, s_m):
    """The contact wire's static height at the CW node nearest s [m]."""
    chain = state.mesh.cw_chains()[0]
    k = chain.nodes[np.argmin(np.abs(state.mesh.node_s_m[chain.nodes] - s_m))]
    return state.mesh.xyz[k, 2] + state.u[6 * k + 2]


@pytest.fixture(scope="module")
def plain():
    from pantoexu import initialise, load_case

    return initialise(load_case(SHORT))


def test_a_point_mass_adds_its_mass_and_sags_the_wire_as_a_string(plain):
    """20 kg on the contact wire midway between two droppers 5.75 m apart: the line's
    mass grows by 20 kg exactly; the wire there sags by m g a b / (T d) = 12.8 mm, the
    string between the droppers (measured 11.9 mm: the droppers give a little, EI holds)."""
    from pantoexu import initialise
    from pantoexu.case import PointMass

    s = 55.0 + (10.25 + 16.0) / 2  # between the second and third droppers of span 1
    state = initialise(case_with(point_masses=(PointMass(s, "contact", 20.0),)))
    assert vertical_mass(state) - vertical_mass(plain) == pytest.approx(20.0, rel=1e-12)
    string = 20.0 * 9.81 * 2.875 * 2.875 / (22000.0 * 5.75)
    assert cw_z(plain, s) - cw_z(state, s) == pytest.approx(string, rel=0.1)


def test_an_insulator_spreads_its_mass_and_stiffens_the_wire(plain):
    from pantoexu import initialise
    from pantoexu.case import PointMass
    from pantoexu.catenary.assemble import beam_properties
    from pantoexu.catenary.line_parts import with_line_parts

    part = PointMass(110.0 + 8.0, "contact", 30.0, length_m=2.0, EI_Nm2=5e4)
    state = initialise(case_with(point_masses=(part,)))
    assert vertical_mass(state) - vertical_mass(plain) == pytest.approx(30.0, rel=1e-12)
    EI = with_line_parts(state.case, state.mesh, beam_properties(state.case, state.mesh))[1]
    s = state.mesh.node_s_m[state.mesh.beam_nodes].mean(axis=1)
    stiff = EI == 5e4
    assert stiff.sum() >= 2 and np.all(np.abs(s[stiff] - 118.0) <= 1.0)


def test_worn_wire_loses_mass_and_stiffness_with_its_area(plain):
    """About 40 m worn to 80 % of its section: the line is lighter by 0.2 x 1.35 kg/m x
    the worn beams' length; their EA 0.8 and EI 0.64 of the new wire's."""
    from pantoexu import initialise
    from pantoexu.case import Wear
    from pantoexu.catenary.assemble import beam_properties
    from pantoexu.catenary.line_parts import with_line_parts

    state = initialise(case_with(wear=(Wear(60.0, 100.0, 0.8),)))
    mesh = state.mesh
    new = beam_properties(state.case, mesh)
    worn = with_line_parts(state.case, mesh, new)
    hit = worn[0] != new[0]
    length = np.linalg.norm(mesh.xyz[mesh.beam_nodes[hit, 1]] - mesh.xyz[mesh.beam_nodes[hit, 0]], axis=1).sum()
    assert 39.0 < length < 41.0
    assert vertical_mass(plain) - vertical_mass(state) == pytest.approx(0.2 * 1.35 * length, rel=1e-9)
    assert np.allclose(worn[0][hit] / new[0][hit], 0.8) and np.allclose(worn[1][hit] / new[1][hit], 0.64)


def test_a_broken_dropper_lets_the_wire_sag_there_and_raises_the_elasticity(plain):
    """Dropper 13 (span 1, at 82.5 m mid-span) missing: the wire hangs lower there, its
    neighbours carry more, and the line is softer there."""
    from pantoexu import initialise
    from pantoexu.catenary.elasticity import ElasticityOptions, elasticity

    state = initialise(case_with(missing_droppers=(13,)))
    s = float(state.layout.dropper_s_m[state.mesh.dropper_layout[13]])
    assert s == pytest.approx(82.5)
    N, N0 = (st.droppers.axial_force(st.u, st.l0_m) for st in (state, plain))
    # as the string between its neighbours 11.5 m apart pulled down by the dropper's force
    # N d / (4 T) = 6.82 mm (measured 6.73 mm: the neighbours stretch, EI holds a little)
    string = N0[13] * 11.5 / (4 * 22000.0)
    assert 0.95 * string < cw_z(plain, s) - cw_z(state, s) < string
    assert N[13] == 0.0 and N[12] > N0[12] and N[14] > N0[14]
    e, e0 = (elasticity(st, ElasticityOptions(step_m=27.5))[1].e_m_per_N[1] for st in (state, plain))
    assert e > 1.05 * e0


def test_a_height_profile_raises_the_wire_by_its_height(plain):
    """+20 mm over the whole line: the contact wire at every dropper of the inner spans
    20 mm higher (measured 19.8-20.2 mm), at the supports too."""
    from pantoexu import initialise
    from pantoexu.case import HeightProfile

    state = initialise(case_with(irregularity=HeightProfile((0.0, 220.0), (20.0, 20.0))))
    drop_s = state.layout.dropper_s_m[state.mesh.dropper_layout]
    for s in list(drop_s[(drop_s > 55.0) & (drop_s < 165.0)]) + [110.0]:
        assert cw_z(state, s) - cw_z(plain, s) == pytest.approx(0.020, abs=1e-3), s


# a random profile: 3.07 mm rms, wavelengths 12-200 m, S falling as n^-2 (variance 9.4 mm^2)
PSD = dict(spatial_frequency_per_m=(1 / 200, 1 / 12), psd_mm2_m=(2000.0, 2000.0 * (200 / 12) ** -2), seed=11)


def test_a_random_height_profile_has_its_spectrum_variance():
    """The harmonics' profile over 50 km: its variance the PSD's integral over the band,
    2000 mm^2 m (n / 0.005)^-2 from 1/200 to 1/12 cycles/m = 9.4 mm^2 (within 3 %), mean 0."""
    from pantoexu.case import HeightPSD
    from pantoexu.case.line_parts import irregularity_mm

    h = irregularity_mm(HeightPSD(**PSD), np.arange(0.0, 50000.0, 0.5))
    assert h.var() == pytest.approx(2000.0 * 0.005 ** 2 * (200 - 12), rel=0.03)
    assert abs(h.mean()) < 0.05


def test_a_random_height_profile_is_the_wire_height(plain):
    """The contact wire at every dropper and inner support h(s) higher than the plain line
    (within 1 mm: the design shape's tolerance; measured 0.50 mm at most, |h| up to 4.7 mm),
    and the case file round-trips the profile."""
    from pantoexu import initialise
    from pantoexu.case import HeightPSD, case_data, parse_case
    from pantoexu.case.line_parts import irregularity_mm

    state = initialise(case_with(irregularity=HeightPSD(**PSD)))
    drop_s = state.layout.dropper_s_m[state.mesh.dropper_layout]
    at = np.concatenate([drop_s, [55.0, 110.0, 165.0]])
    h = irregularity_mm(state.case.catenary.irregularity, at)
    rise = np.array([cw_z(state, s) - cw_z(plain, s) for s in at]) * 1e3
    assert np.abs(h).max() > 3.0
    assert np.abs(rise - h).max() < 1.0
    assert parse_case(case_data(state.case), state.case.file) == state.case


@pytest.mark.parametrize("edit, field, says", [
    ("spatial_frequency_per_m = [0.005, 0.2]\npsd_mm2_m = [100.0, 1.0]\n",
     "catenary.irregularity.spatial_frequency_per_m", "shorter waves would alias"),
    ("spatial_frequency_per_m = [0.005, 0.05]\npsd_mm2_m = [1e6, 1e5]\n", "catenary.irregularity.psd_mm2_m",
     "within +-100 mm"),
    ("spatial_frequency_per_m = [0.05, 0.005]\npsd_mm2_m = [1.0, 1.0]\n",
     "catenary.irregularity.spatial_frequency_per_m", "increasing strictly"),
    ("s_m = [0.0, 100.0]\nheight_mm = [0.0, 5.0]\nspatial_frequency_per_m = [0.005, 0.05]\npsd_mm2_m = [1.0, 1.0]\n",
     "catenary.irregularity.psd_mm2_m", "not both"),
])
def test_bad_height_profiles_are_one_line_exit_2(tmp_path, capsys, edit, field, says):
    from conftest import assert_check_refuses

    assert_check_refuses(tmp_path, capsys, "[catenary.irregularity]\n" + edit, field, says, SHORT)


@pytest.mark.parametrize("edit, field, says", [
    ("\n[[catenary.point_masses]]\ns_m = 500.0\nwire = \"contact\"\nmass_kg = 5.0\n", "catenary.point_masses.0.s_m",
     "on the line between its first and last poles"),
    ("\n[[catenary.point_masses]]\ns_m = 50.0\nwire = \"dropper\"\nmass_kg = 5.0\n", "catenary.point_masses.0.wire",
     "allowed: contact, messenger"),
    ("\n[catenary.defects]\nmissing_droppers = [99]\n", "catenary.defects.missing_droppers", "indices 0..35"),
    ("\n[[catenary.wear]]\nfrom_m = 10.0\nto_m = 20.0\nremaining_area = 0.0\n", "catenary.wear.0.remaining_area",
     "must be >= 0.5"),
    ("\n[[catenary.wear]]\nfrom_m = 30.0\nto_m = 20.0\nremaining_area = 0.9\n", "catenary.wear.0.to_m",
     "ends after it starts"),
])
def test_bad_line_parts_are_one_line_exit_2(tmp_path, capsys, edit, field, says):
    from conftest import assert_check_refuses

    assert_check_refuses(tmp_path, capsys, edit, field, says, SHORT)


@pytest.mark.slow
def test_both_solvers_agree_on_a_line_that_carries_parts():
    """A section insulator, a broken dropper and a worn stretch on the short straight case:
    the solvers agree within the usual tolerances."""
    from conftest import assert_solvers_agree
    from pantoexu import initialise, simulate
    from pantoexu.case import PointMass, Wear

    state = initialise(case_with(point_masses=(PointMass(96.0, "contact", 25.0, 2.0, 3e4),), missing_droppers=(20,),
                                 wear=(Wear(120.0, 150.0, 0.8),)))
    assert_solvers_agree(simulate(state, "exudyn"), simulate(state, "cosim"))
