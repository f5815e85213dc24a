"""The physical laws of the catenary's nonlinear parts, one module each, as pure functions.

- :mod:`.dropper`: a dropper's axial force from its elongation (tension only) and the
  rule that decides whether it is slack;
- :mod:`.penalty`: the strip-wire penalty contact, its force and derivative from the gap.

The statics (catenary.statics), the monolithic model's parts (dynamics.droppers,
contact), the step solve (step_compliance) and the moving window (through those parts)
call these functions, and nothing else writes the laws out. The co-simulation reference
(pantoexu.cosim) keeps its own independent implementation on purpose: it is the check.

The scalar functions are compiled with numba (``inline="always"``) so that the compiled
kernels of the model call them at no cost; each is also callable from Python.

Adding a different law: write a module beside these with the same functions and the
same signatures (a dropper law's ``total_force`` and ``is_slack_after``, a contact
law's ``force``, ``derivative`` and ``penetration_m``), give it a contract test in
tests/test_laws.py (its closed-form values, its derivative against a difference
quotient), and import it in the callers named above in place of this one.
"""
