"""Shared helpers: case files edited as text, a straight beam chain for FE checks, and the
solver-agreement assertions."""
from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]


def pytest_collection_modifyitems(config, items):
    """The validation runs (marked `validation`) run only when -m names them: neither the
    full suite (CI) nor the quick tier (-m "not slow") takes them."""
    if "validation" in (config.getoption("-m") or ""):
        return
    kept = [item for item in items if item.get_closest_marker("validation") is None]
    if len(kept) < len(items):
        config.hook.pytest_deselected(items=[item for item in items if item not in kept])
        items[:] = kept
CASES = ROOT / "cases"


def case_files() -> list[Path]:
    """The bundled case files (cases/**.toml but the sweep plans among them, [[variant]] lists,
    and the pantographs' own files of cases/pantographs, one [pantograph] table each)."""
    import tomllib

    return [p for p in sorted(CASES.glob("**/*.toml"))
            if "variant" not in (d := tomllib.loads(p.read_text())) and set(d) != {"pantograph"}]
STRAIGHT = CASES / "curve_insertion" / "straight.toml"


def edited_case(tmp_path: Path, replacements: list[tuple[str, str]], base: Path = STRAIGHT,
                name: str = "case.toml") -> Path:
    """Write a copy of `base` with regex replacements applied (each must match)."""
    text = base.read_text()
    for pattern, repl in replacements:
        new, n = re.subn(pattern, repl, text, count=1, flags=re.M)
        assert n == 1, f"pattern {pattern!r} not found"
        text = new
    p = tmp_path / name
    p.write_text(text)
    return p


def table_text(name: str, fields: dict, edit: str) -> str:
    """TOML text of table `name` with `fields` (key -> TOML value text), the one that
    `edit` ("key = value" lines) sets replaced by it."""
    key = edit.split(" = ")[0]
    body = "\n".join(f"{k} = {v}" for k, v in fields.items() if k != key)
    return f"[{name}]\n{body}\n{edit}"


def assert_check_refuses(tmp_path: Path, capsys, tables: str, field: str, says: str, base: Path) -> None:
    """`pantoexu check` on `base` with `tables` (TOML text) inserted before its
    [catenary.contact_wire] exits 2 with one line naming `field` and saying `says`."""
    from pantoexu.cli import main

    path = edited_case(tmp_path, [(r"^\[catenary.contact_wire\]", tables.strip("\n") + "\n\n[catenary.contact_wire]")],
                       base=base)
    assert main(["check", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and f"'{field}'" in err and says in err, err


def horn_case(tmp_path: Path, name: str = "horn.toml") -> Path:
    """A valid case whose run dewires: the short overlap with the out-of-running wire only
    20 mm up where it runs beyond the strip's end (allowed: above the uplift allowance,
    10 mm here). The pantograph pushes the wires up and the strip's end strikes it
    near s = 102 m."""
    return edited_case(tmp_path, [(r"^pole = 2\nlateral_mm = 100.0", "pole = 2\nlateral_mm = 700.0\nraise_m = 0.02"),
                                  (r"^uplift_allowance_m = 0.16", "uplift_allowance_m = 0.01")],
                       base=ROOT / "tests" / "data" / "short_overlap.toml", name=name)


def beam_chain(p0, p1, n_el, EA, EI, GJ, rho_A, r2=1e-5, tension=0.0):
    """Global K, M (dense) of a straight chain of n_el beams from p0 to p1."""
    from pantoexu.catenary.assemble import node_dofs, scatter
    from pantoexu.catenary.beam import beam_local, local_axes, rotate

    p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
    t = np.linspace(0, 1, n_el + 1)
    xyz = p0 + t[:, None] * (p1 - p0)
    conn = np.stack([np.arange(n_el), np.arange(1, n_el + 1)], axis=1)
    R, L = local_axes(xyz[conn[:, 0]], xyz[conn[:, 1]])
    o = np.ones(n_el)
    KL, KG, M = beam_local(L, EA * o, EI * o, GJ * o, rho_A * o, rho_A * r2 * o, r2 * o)
    n = 6 * (n_el + 1)
    dofs = node_dofs(conn)
    K = scatter(rotate(KL + tension * KG, R), dofs, n).toarray()
    return K, scatter(rotate(M, R), dofs, n).toarray(), xyz


@pytest.fixture(scope="session")
def straight_state():
    from pantoexu import initialise, load_case

    return initialise(load_case(STRAIGHT))


def assert_solvers_agree(mono, ref):
    """The tolerances between the monolithic run and the reference: mean 0.5 %,
    standard deviation 2 %, maximum 3 %, the same window, filtered forces correlated > 0.99."""
    from pantoexu import statistics
    from pantoexu.results import filtered_force, window_mask

    a, b = statistics(mono).contact_force_N, statistics(ref).contact_force_N
    assert abs(a.mean / b.mean - 1) < 0.005
    assert abs(a.std / b.std - 1) < 0.02
    assert abs(a.max / b.max - 1) < 0.03
    w = window_mask(mono)
    assert np.array_equal(w, window_mask(ref))
    assert np.corrcoef(filtered_force(mono)[w], filtered_force(ref)[w])[0, 1] > 0.99
