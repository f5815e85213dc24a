"""Non-zeros of the catenary's matrices in global axes and in nodal frames (round 9).

    python notes/scripts/nodal_frames_nnz.py

Prints one markdown row per line, window and set of frames: free DOFs, non-zeros of M,
K, C, and of the LU (scipy splu, COLAMD) of the Newmark step matrix at dt = 1.25 ms.
Results: notes/performance.md, round 9.
"""
from pathlib import Path

import numpy as np
from scipy.sparse.linalg import splu

from pantoexu import initialise, load_case
from pantoexu.catenary.frames import NodalFrames, model_catenary, nodal_frames
from pantoexu.window import span_window

CASES = Path(__file__).resolve().parents[2] / "cases" / "curve_insertion"
H = 0.00125

for name in ("straight", "r4000"):
    state = initialise(load_case(CASES / f"{name}.toml"))
    for label, st in (("whole line", state), ("window (2, 3) at pole 12", span_window(state, 12, 2, 3))):
        kept = nodal_frames(st.mesh)
        keys = np.concatenate([c.key_nodes for c in st.mesh.chains])
        inner = kept.R.copy()
        inner[keys] = np.eye(3)
        for frames_label, frames in (("global axes", NodalFrames(np.tile(np.eye(3), (st.mesh.n_nodes, 1, 1)))),
                                     ("inner nodes in their elements' axes", NodalFrames(inner)),
                                     ("and key nodes level (kept)", kept)):
            cat = model_catenary(st, frames)
            lu = splu((cat.M / (0.25 * H * H) + cat.C * 2 / H + cat.K).tocsc())
            print(f"| {name} | {label} | {len(cat.free)} | {frames_label} | {cat.M.nnz} | {cat.K.nnz} | "
                  f"{cat.C.nnz} | {lu.L.nnz + lu.U.nnz} |", flush=True)
