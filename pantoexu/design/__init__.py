"""Layout design from the criteria (method.md 13): poles, spans and staggers for a track.

- :mod:`.rule`: the closed forms (the wire's pull on an arm, its path and blow-out) and
  the design rule per radius they imply;
- :mod:`.layout`: the walk along a track that places the poles and staggers, and the
  case it makes;
- :mod:`.check`: the layouts through the statics, and ranked by runs at the design speed;
- :mod:`.report`: design.md, design.png, rule.md;
- :mod:`.command`: `pantoexu design`.
"""
from .layout import Candidate, DesignError, candidates, layout_case, walk
from .rule import DesignLimits, LineData, rule_for_radius

__all__ = ["Candidate", "DesignError", "DesignLimits", "LineData", "candidates", "layout_case", "rule_for_radius", "walk"]
