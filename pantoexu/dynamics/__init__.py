"""The monolithic Exudyn model's physical parts, one module each.

Each part adds its items to the Exudyn system, reads its coordinates' indices once the
system is assembled, does its work before a step, in the pre-Newton residual and after
Newton, and hands its state over to the next model of a moving catenary window:

- :mod:`.catenary`: the catenary as one ObjectGenericODE2 (nodes, held DOFs, the steady
  arms' records, locators of wire coordinates);
- :mod:`.pantograph`: the base's prescribed motion, the three masses on their prismatic
  joints, the stage spring-dampers and the uplift;
- :mod:`.droppers`: the slack set and the compensating loads of slack droppers;
- :mod:`.contact`: the strip-wire penalty contact on every contact wire.

:class:`pantoexu.monolithic.MonolithicModel` assembles them; :mod:`.step_loads` couples
the contact's and the droppers' loads in each Newton iteration, :mod:`.record` keeps each
step and stops a run that failed, :mod:`.views` holds the views of Exudyn's state they read.
"""
