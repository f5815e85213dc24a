"""Approval studies (method.md 13): a case judged over a speed range with one and two
raised pantographs, tolerances and wind, against the criteria of EN 50367 and the TSI.

- :mod:`.criteria`: the criteria as data (pantoexu/rules/criteria.toml), per system and
  speed range, each citing its clause and saying whether that was verified;
- :mod:`.study`: the study's jobs on the sweep machinery, and its run;
- :mod:`.verdict`: each criterion's value, limit and margin, worst over the samples, and
  the highest speed that passes;
- :mod:`.dossier`: DIR/report.html, the self-contained dossier;
- :mod:`.command`: `pantoexu approve`.
"""
from .criteria import Criterion, criteria_for, criteria_table
from .study import ApprovalStudy, plan_study, run_study, tsi_spacing_m
from .verdict import StudyRun, verdict

__all__ = ["ApprovalStudy", "Criterion", "StudyRun", "criteria_for", "criteria_table", "plan_study", "run_study",
           "tsi_spacing_m", "verdict"]
