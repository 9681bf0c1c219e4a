"""Speed of the single-phase solvers (prints figures; nothing here is asserted by the tests).

The Figs 5 + 6 sweep: 4 fluids (Newtonian, power law n = 0.3, 0.6, 0.9) × 11 rim shear rates
(0, 10, …, 100 1/s) × meshes M1–M3, P2. Once with the swirl solver, once with the full
Navier–Stokes solver at ρ = 1000 kg/m³ (each sweep continues from the previous shear rate's
solution), and one full-NS solve at Re = 10 on M2. Targets on the 2-core machine: ≤ 5 s, ≤ 60 s, ≤ 2 s.
The cost of the decorated-forms assembly is printed beside the vectorised one for comparison.

    python benchmarks/single_phase.py [--json FILE] [--repeat N]
"""
from __future__ import annotations

import argparse
import json
import time

import numpy as np

from primer import ParallelPlate, fem
from primer.fem.navier_stokes import ns_discretisation
from primer.rheology import Newtonian, PowerLaw

FLUIDS = {"newtonian": Newtonian(1e-3), "n=0.3": PowerLaw(1e-3, 0.3), "n=0.6": PowerLaw(1e-3, 0.6),
          "n=0.9": PowerLaw(1e-3, 0.9)}
RATES = np.linspace(0.0, 100.0, 11)
MESHES = ("M1", "M2", "M3")


def sweep_swirl(plate):
    n = 0
    for law in FLUIDS.values():
        for mesh in MESHES:
            for g in RATES:
                fem.solve_swirl(plate, law, g, mesh=mesh)
                n += 1
    return n


def sweep_navier_stokes(plate):
    n, iterations = 0, 0
    for law in FLUIDS.values():
        for mesh in MESHES:
            x = None
            for g in RATES:
                r = fem.solve_navier_stokes(plate, law, g, density=1000.0, mesh=mesh, initial=x)
                x = r
                n += 1
                iterations += r.iterations
    return n, iterations


def timed(fn, repeat):
    best, out = np.inf, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--json", help="write the figures to this JSON file")
    p.add_argument("--repeat", type=int, default=1, help="repeat each timing, keep the best (default 1)")
    args = p.parse_args(argv)
    plate = ParallelPlate()
    # warm the mesh/basis caches once (what a lesson or a sweep pays a single time)
    t0 = time.perf_counter()
    for m in MESHES:
        fem.solve_swirl(plate, Newtonian(), 1.0, mesh=m)
        ns_discretisation(plate, m).features
    setup = time.perf_counter() - t0
    t_swirl, n_swirl = timed(lambda: sweep_swirl(plate), args.repeat)
    t_ns, (n_ns, it_ns) = timed(lambda: sweep_navier_stokes(plate), args.repeat)
    omega10 = 10 * 1e-3 / (1000.0 * plate.gap**2)
    t_re10, r = timed(lambda: fem.solve_navier_stokes(plate, Newtonian(), omega=omega10, density=1000.0, mesh="M2"),
                      max(args.repeat, 3))
    d = ns_discretisation(plate, "M2")
    x = r.x
    t_fast, _ = timed(lambda: d.jacobian(Newtonian(), 1000.0, x), 3)
    d.assembly = "forms"
    t_forms, _ = timed(lambda: d.jacobian(Newtonian(), 1000.0, x), 1)
    del d.assembly
    rows = [
        {"case": "swirl sweep Figs 5+6 (4 fluids × 11 rates × M1–M3)", "solves": n_swirl, "seconds": t_swirl, "target_s": 5.0},
        {"case": "full NS sweep, ρ = 1000", "solves": n_ns, "newton_iterations": it_ns, "seconds": t_ns, "target_s": 60.0},
        {"case": "one full NS solve, Re = 10, M2", "solves": 1, "newton_iterations": r.iterations, "seconds": t_re10, "target_s": 2.0},
        {"case": "NS Jacobian M2: vectorised", "seconds": t_fast},
        {"case": "NS Jacobian M2: decorated skfem forms", "seconds": t_forms},
        {"case": "set-up (bases, features) M1–M3, once", "seconds": setup},
    ]
    print(f"{'case':58s} {'solves':>7s} {'seconds':>9s} {'target':>7s}")
    for row in rows:
        tgt = row.get("target_s")
        flag = "" if tgt is None else ("  ok" if row["seconds"] <= tgt else "  over")
        print(f"{row['case']:58s} {row.get('solves', ''):>7} {row['seconds']:9.3f} {'' if tgt is None else tgt:>7}{flag}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=2)
    return rows


if __name__ == "__main__":
    main()
