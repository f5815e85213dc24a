"""The monolithic Exudyn model's physical parts, one module each.

Every part offers the same interface (:mod:`.part`): ``add_to(mbs)`` adds its Exudyn
items, ``index(mbs)`` reads its coordinates' indices once the system is assembled, and
``before_step(views, t, step)`` does its work before each step (most parts none); a part
a moving window hands over also has ``handover(...)``. The parts:

- :mod:`.catenary`: the catenary as one ObjectGenericODE2 (nodes, held DOFs, the steady
  arms' records, locators of wire coordinates);
- :mod:`.pantograph`: the base's prescribed motion (:mod:`.base_motion`), the chain of
  masses on prismatic joints, the stage spring-dampers and the uplift, for any
  pantographs.Pantograph;
- :mod:`.droppers`: the slack set and the compensating loads of slack droppers (the law:
  laws.dropper);
- :mod:`.contact_loads`: the strip-wire penalty contact's loads on every contact wire
  (the law: laws.penalty);
- :mod:`.wind`: the turbulent drag, written into the catenary object's force vector.

:class:`pantoexu.monolithic.MonolithicModel` builds them, adds them to the system in
order, assembles and solves; :mod:`.step_loads` couples the contact's and the droppers'
loads in each Newton iteration, :mod:`.record` keeps each step and stops a run that
failed, :mod:`.views` holds the views of Exudyn's state they read.
"""
