"""Cost of the coupled CFD-DEM rheometer (prints figures; nothing is asserted by the tests).

For φ = 0.10 and 0.30 at γ̇_R = 100 1/s: wall time per coupling step and per simulated second, split
into DEM / fluid / coupling (kernel, drag, forces), for the scaled default and for the paper's
parameters (E = 3 GPa, DEM dt = 1e-7 s, CFD dt = 1e-5 s; a few coupling steps only).

    python benchmarks/cfd_dem.py [--steps N] [--json FILE]
"""
from __future__ import annotations

import argparse
import json
import time

from primer.coupling.rheometer import CoupledRheometer, SuspensionCase


def measure(case, steps):
    t0 = time.perf_counter()
    sim = CoupledRheometer(case)
    setup = time.perf_counter() - t0
    sim.step()                      # warm-up (numba compilation, first factorisation)
    recs = [sim.step() for _ in range(steps)]
    per = {k: sum(getattr(r, k) for r in recs) / steps for k in ("dem_seconds", "fluid_seconds", "coupling_seconds")}
    total = sum(per.values())
    return {"phi": case.phi, "n_particles": sim.n, "youngs_modulus": case.youngs_modulus, "dem_dt": case.dem_dt,
            "cfd_dt": case.cfd_dt, "coupling_interval": case.coupling_interval, "setup_s": setup,
            "per_coupling_step_s": total, **{f"per_step_{k}": v for k, v in per.items()},
            "per_simulated_second_s": total / case.cfd_dt,
            "ns_per_particle_step_dem": per["dem_seconds"] / max(sim.n * case.coupling_interval, 1) * 1e9}


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--steps", type=int, default=20, help="coupling steps timed per case (default 20)")
    p.add_argument("--json", help="write the figures to this JSON file")
    args = p.parse_args(argv)
    rows = []
    for label, make in (("scaled default", SuspensionCase), ("paper parameters", SuspensionCase.paper)):
        for phi in (0.10, 0.30):
            row = measure(make(phi=phi, shear_rate=100.0), args.steps if label == "scaled default" else max(2, args.steps // 10))
            row["case"] = label
            rows.append(row)
    print(f"{'case':18s} {'φ':>5s} {'N':>6s} {'s/coupling step':>16s} {'DEM':>7s} {'fluid':>7s} {'coupling':>8s} "
          f"{'s per simulated s':>18s} {'DEM ns/p-step':>13s}")
    for r in rows:
        print(f"{r['case']:18s} {r['phi']:5.2f} {r['n_particles']:6d} {r['per_coupling_step_s']:16.3f} "
              f"{r['per_step_dem_seconds']:7.3f} {r['per_step_fluid_seconds']:7.3f} {r['per_step_coupling_seconds']:8.3f} "
              f"{r['per_simulated_second_s']:18.0f} {r['ns_per_particle_step_dem']:13.1f}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=2)
    return rows


if __name__ == "__main__":
    main()
