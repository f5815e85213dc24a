"""Physical, numerical and normative constants, each defined once.

- G: standard gravity [m/s^2], along -z of the global frame (method.md 1).
- NEWMARK_BETA, NEWMARK_GAMMA: the trapezoidal rule (Newmark's average acceleration),
  what both solvers integrate with (method.md 9): no numerical damping.
- FMAX_LIMIT_N, STD_LIMIT_FRACTION: the contact-force limits of the published study and
  EN 50367: F_max <= 350 N, sigma <= 0.3 F_m (method.md 10).
- ARM_LATERAL_MIN_N, ARM_ANGLE_MAX_DEG: the steady arm's design rules from practice
  (Kiessling et al., Contact Lines for Electric Railways; method.md 5): the wire's
  lateral force on an arm at least 80 N, the arm at most 20 degrees from horizontal.

>>> from pantoexu.constants import FMAX_LIMIT_N, STD_LIMIT_FRACTION
>>> FMAX_LIMIT_N, STD_LIMIT_FRACTION * 157.3 > 47
(350.0, True)
"""

G = 9.81
NEWMARK_BETA = 0.25
NEWMARK_GAMMA = 0.5
FMAX_LIMIT_N = 350.0
STD_LIMIT_FRACTION = 0.3
ARM_LATERAL_MIN_N = 80.0
ARM_ANGLE_MAX_DEG = 20.0
