"""Scripting the model: a parameter changed in code, Exudyn sensors on the pantograph's
head and on the contact wire at mid-span, and the run's time series as named columns.

    python cases/scripting/sensors.py            # the straight benchmark case, 250 km/h
    python cases/scripting/sensors.py --quick    # 30 m of passage (what the tests run)

What it shows:
- `pantoexu.vary(case, {...})`: fields changed by their dotted paths in the case file,
  validated as the file would be (a bad value is the case file's one-line error);
- `simulate(..., on_build=hook)`: the hook gets every Exudyn model the run builds (one
  for the whole line, one per window with --dynamic-spans) before it is assembled, so
  sensors and loads added to `model.mbs` work in every mode;
- the locators: `model.pantograph.bodies` (m1, m2, m3: the head is bodies[2]),
  `model.catenary.locate(s, "contact", "z")` (the Exudyn node and coordinate of the
  contact wire's vertical displacement nearest track position s);
- `pantoexu.time_series(run)`: the run's columns (what contact_force.csv holds) as numpy
  arrays, ready for `pandas.DataFrame(...)`.
"""
from __future__ import annotations

import argparse
from pathlib import Path

import exudyn as exu
import numpy as np
from exudyn.utilities import SensorBody, SensorNode

import pantoexu

CASE = Path(__file__).resolve().parents[1] / "curve_insertion" / "straight.toml"


def main(argv=None) -> dict:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true", help="30 m of passage only")
    args = p.parse_args(argv)

    case = pantoexu.vary(pantoexu.load_case(CASE), {"run.speed_kmh": 250.0, "catenary.droppers.EA_N": 1.5e5})
    state = pantoexu.initialise(case)
    poles = state.layout.pole_s_m
    mid_span = 0.5 * (poles[12] + poles[13]) if not args.quick else 0.5 * (poles[1] + poles[2])
    sensors = []

    def add_sensors(model):
        head = model.pantograph.bodies[2]
        wire = model.catenary.locate(mid_span, "contact", "z")
        sensors.append((model, wire,
                        model.mbs.AddSensor(SensorBody(bodyNumber=head, storeInternal=True,
                                                       outputVariableType=exu.OutputVariableType.Position)),
                        model.mbs.AddSensor(SensorNode(nodeNumber=wire.node, storeInternal=True,
                                                       outputVariableType=exu.OutputVariableType.Coordinates))))

    extent = dict(start_m=poles[1] + 2.0, end_m=poles[1] + 32.0) if args.quick else {}
    run = pantoexu.simulate(state, on_build=add_sensors, **extent)

    model, wire, head_sensor, wire_sensor = sensors[0]
    head = model.mbs.GetSensorStoredData(head_sensor)  # t, x, y, z
    node = model.mbs.GetSensorStoredData(wire_sensor)  # t, then the node's coordinates
    # the coordinate is the displacement along the node's own axis; wire.axis[2] of it is vertical
    uplift = node[:, 1 + wire.coordinate] * wire.axis[2] - node[0, 1 + wire.coordinate] * wire.axis[2]
    table = pantoexu.time_series(run)
    out = {"head_z_range_m": float(np.ptp(head[:, 3])), "wire_uplift_max_m": float(uplift.max()),
           "wire_s_m": wire.s_m, "mean_force_N": float(table["force_raw_N"].mean()), "columns": list(table)}
    print(f"speed {case.run.speed_kmh:g} km/h, dropper EA {case.catenary.droppers.EA_N:g} N")
    print(f"head: vertical travel {out['head_z_range_m'] * 1000:.1f} mm over {len(head)} samples")
    print(f"contact wire at s = {wire.s_m:.2f} m (Exudyn node {wire.node}, coordinate {wire.coordinate}): "
          f"largest uplift {out['wire_uplift_max_m'] * 1000:.1f} mm")
    print(f"time series: {len(table['t_s'])} rows, columns {', '.join(out['columns'])}")
    return out


if __name__ == "__main__":
    main()
