"""Exudyn's solver settings for a passage: implicit Newmark, modified Newton, sparse LU."""
from __future__ import annotations

import exudyn as exu

from ..constants import NEWMARK_BETA, NEWMARK_GAMMA
from ..options import NewtonOptions
from ..passage import Passage


def solver_settings(passage: Passage, newton: NewtonOptions, continued: bool,
                    time_offset_s: float = 0.0) -> exu.SimulationSettings:
    """The trapezoidal rule (Newmark beta 1/4, gamma 1/2: method.md 9) over the passage's
    steps, index-3 constraints (the rheonomic base joint needs them), modified Newton
    with one Jacobian kept until a part asks for a refresh, Eigen's sparse LU.
    continued: the integration goes on from handed-over accelerations (no initial ones);
    time_offset_s: the passage's time at the model's start (Exudyn's time runs from it)."""
    ss = exu.SimulationSettings()
    ti = ss.timeIntegration
    ti.numberOfSteps = passage.n_steps
    ti.startTime = time_offset_s
    ti.endTime = time_offset_s + passage.duration_s
    ti.generalizedAlpha.useNewmark = True
    ti.generalizedAlpha.newmarkBeta = NEWMARK_BETA
    ti.generalizedAlpha.newmarkGamma = NEWMARK_GAMMA
    ti.generalizedAlpha.useIndex2Constraints = False
    ti.generalizedAlpha.computeInitialAccelerations = not continued
    ti.generalizedAlpha.resetAccelerations = False
    ti.newton.useModifiedNewton = True
    ti.newton.modifiedNewtonJacUpdatePerStep = False
    ti.newton.relativeTolerance = newton.relative_tolerance
    ti.newton.absoluteTolerance = newton.absolute_tolerance
    ti.newton.maxIterations = newton.max_iterations
    ti.verboseMode = 0
    ti.adaptiveStep = False
    ti.discontinuous.iterationTolerance = 0.5  # any change of the slack set repeats the step
    ti.discontinuous.maxIterations = newton.discontinuous_iterations
    ss.linearSolver.solverType = exu.LinearSolverType.EigenSparse
    ss.solution.file.write = False
    ss.show.statistics = False
    ss.show.computationTime = False
    return ss


# what a user's on_build may change in MonolithicModel.settings: output, not numerics
HOOK_SETTINGS = ("solution.", "show.", "consolePrecision", "timeIntegration.verboseMode",
                 "timeIntegration.verboseModeFile", "timeIntegration.stepInformation")


def flat_settings(settings: exu.SimulationSettings) -> dict:
    """The settings as one level of dotted names (solution.sensors.writePeriod: 0.01, ...)."""
    out = {}

    def walk(d, prefix):
        for k, v in d.items():
            if isinstance(v, dict):
                walk(v, f"{prefix}{k}.")
            else:
                out[prefix + k] = v
    walk(settings.GetDictionary(), "")
    return out


def changed_numerics(before: dict, settings: exu.SimulationSettings) -> list[str]:
    """The settings changed since `before` (flat_settings) that are not HOOK_SETTINGS."""
    now = flat_settings(settings)
    return sorted(k for k in now if now[k] != before.get(k) and not k.startswith(HOOK_SETTINGS))
