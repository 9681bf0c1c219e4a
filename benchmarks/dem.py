"""DEM speed benchmark: ns per particle-step of the periodic sheared slab (issue 4).

Cases (all r = 100 µm, ρ = 1000 kg/m³, ν = 0.33, e = 0.9, μ = 0.3, skin 0.3 r, top wall at U = 0.05 m/s):

* ``slab_phi010``: L = 26.59 mm, H = 0.5 mm, N = 8,440 (φ = 0.10), E = 3e9 Pa, dt = 1e-7 s;
* ``slab_phi030``: same box, N = 25,300 (φ = 0.30);
  both from a seeded RSA packing with random initial speeds ~0.01 m/s (Gaussian components, σ = 0.01/√3);
* ``dense_phi058``: the state ``../shared/benchmarks/slab_dense_phi058.txt`` (25,000 spheres, L = 19.00 mm),
  E = 5e6 Pa, dt = 7.788e-7 s, at rest; skipped with a message if the file is absent.

Each case: ``--warmup`` steps (default 2,000), then ``--steps`` timed steps (default 10,000), for 1 and 2
threads (``numba.set_num_threads``). The timed loop is ``Simulation.step`` in chunks of 1,000 steps
(Python overhead per chunk is negligible). The ``host`` column is the speed-up of a compute-only parallel
loop measured just before and just after each multi-thread run (the lower of the two): about 2.0 when the
machine gives this process both cores, lower when another job or the hypervisor takes one. Read a
two-thread result against it (two threads need an idle machine; ``OMP_WAIT_POLICY=PASSIVE`` keeps them
from being slower than one on a busy one). The last column gives the fastest, median and slowest chunk
of 1,000 steps of the timed run: a wide spread is the host, not the code (the figure that counts is
still the whole run, ``ns/p-step``).

``--kernels`` times ``forces.pair_forces`` and ``integrate.gather_and_integrate`` separately on the
benchmark states (minimum of 7 repetitions of 50 calls, ns per particle). ``--startup`` times a fresh
process from launch to the end of its first step, in fresh processes one after the other with a new,
empty numba cache: the first compiles (cold), the later ones load the cache (warm; the issue's target is
a warm start within 2 s).

Usage::

    python benchmarks/dem.py                          # full benchmark (several minutes)
    python benchmarks/dem.py --steps 1000 --warmup 200 --cases slab_phi010
    python benchmarks/dem.py --json benchmarks/results/dem-DATE.json --label v13 --note "what changed"
    python benchmarks/dem.py --startup [--json benchmarks/results/dem_startup-DATE.json]
    python benchmarks/dem.py --kernels

``--json FILE`` writes the run as a measurement file (format: ``benchmarks/page.py``): the date, the
machine, the commit, the settings and one record per case and thread count, as one set named
``--label`` (default: the commit) with ``--note`` (what changed since the last measurement, what it
bought) and ``--host`` (how busy the machine was). Committed into ``benchmarks/results/``, it becomes a
row of the site's benchmarks page (``lessons/benchmarks.md``): the measurements of past sessions, and
what each optimisation bought, are there, not here.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import page  # noqa: E402  (benchmarks/page.py: the measurement file format)

CASES = {
    "slab_phi010": dict(phi=0.10, n=8440),
    "slab_phi030": dict(phi=0.30, n=25300),
    "dense_phi058": dict(phi=0.58, n=25000),
}

L = 26.59e-3
H = 0.5e-3
R = 100e-6
DENSE_FILE = Path(__file__).resolve().parent.parent / ".." / "shared" / "benchmarks" / "slab_dense_phi058.txt"


def make_case(name: str, seed: int = 1):
    """Build (Simulation, description) for a case; returns None (with a message) if data is missing."""
    from primer.dem import Material, Simulation, State, pack_slab, periodic_slab
    if name == "dense_phi058":
        path = DENSE_FILE.resolve()
        if not path.exists():
            print(f"[skip] {name}: {path} not found", file=sys.stderr)
            return None
        pos = np.loadtxt(path)
        mat = Material(youngs_modulus=5e6, poisson_ratio=0.33, restitution=0.9, friction=0.3, density=1000.0)
        length = 1.900269991e-02
        dt = 7.788e-7
        vel = None
    else:
        phi = CASES[name]["phi"]
        mat = Material(youngs_modulus=3e9, poisson_ratio=0.33, restitution=0.9, friction=0.3, density=1000.0)
        length = L
        # N fixed by the issue (8,440 / 25,300): choose phi so that round(phi V / v_p) == N
        n = CASES[name]["n"]
        phi = n * 4 / 3 * math.pi * R**3 / (L * L * H)
        pk = pack_slab(phi, L, L, H, R, seed=seed, method="rsa")
        pos = pk.pos
        rng = np.random.default_rng(seed)
        vel = rng.normal(0.0, 0.01 / math.sqrt(3.0), size=pos.shape)
        dt = 1e-7
    state = State.from_positions(pos, R, mat.density, vel=vel)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")      # dt = 1e-7 s is 0.31 T_R for E = 3 GPa (the paper's value)
        sim = Simulation(mat, state, periodic_slab(length, length, H, 0.05), dt=dt, skin=0.3 * R)
    sim.sort_spatially()
    return sim


_PROBE = None


def host_speedup(threads: int, n: int = 4000, repeats: int = 5) -> float:
    """How much faster ``threads`` threads run a compute-only parallel loop (sines, no memory traffic)
    than one, right now: close to ``threads`` on an idle machine, lower when the host gives the
    process less than its cores. Printed beside each multi-thread result, so that a low speed-up
    can be told apart from a busy machine."""
    global _PROBE
    import numba
    if _PROBE is None:
        @numba.njit(parallel=True, cache=True)
        def probe(out):
            for i in numba.prange(out.shape[0]):
                acc = 0.0
                for k in range(400):
                    acc += math.sin(i * 1e-3 + k)
                out[i] = acc
        _PROBE = probe
    out = np.empty(n)
    best = {}
    for th in (1, threads):
        numba.set_num_threads(th)
        _PROBE(out)
        best[th] = min(_timed(lambda: _PROBE(out)) for _ in range(repeats))
    return best[1] / best[threads]


def _timed(f) -> float:
    t0 = time.perf_counter()
    f()
    return time.perf_counter() - t0


def bench_case(name: str, threads: int, steps: int, warmup: int, chunk: int = 1000) -> dict | None:
    import numba
    sim = make_case(name)
    if sim is None:
        return None
    numba.set_num_threads(threads)
    done = 0
    while done < warmup:
        n = min(chunk, warmup - done)
        sim.step(n)
        done += n
    contacts = []
    host = [host_speedup(threads)] if threads > 1 else []
    numba.set_num_threads(threads)
    t0 = time.perf_counter()
    done, chunk_ns = 0, []
    while done < steps:
        n = min(chunk, steps - done)
        tc = time.perf_counter()
        info = sim.step(n)
        chunk_ns.append((time.perf_counter() - tc) / (n * sim.state.n) * 1e9)
        contacts.append((int(info[3]) * 2 + int(info[4])) / sim.state.n)
        done += n
    elapsed = time.perf_counter() - t0
    if threads > 1:
        host.append(host_speedup(threads))
        numba.set_num_threads(threads)
    n = sim.state.n
    return dict(case=name, phi=round(n * 4 / 3 * math.pi * R**3 / sim.domain.volume, 4), n_particles=n,
                threads=threads, steps=steps, warmup=warmup,
                contacts_per_particle=float(np.mean(contacts)) if contacts else 0.0,
                ns_per_particle_step=elapsed / (steps * n) * 1e9, seconds=elapsed,
                ns_per_particle_step_chunks=[min(chunk_ns), float(np.median(chunk_ns)), max(chunk_ns)],
                rebuilds=sim.rebuilds, host_speedup=min(host) if host else 1.0)


def time_kernels(name: str, threads: int = 1, warmup: int = 200) -> dict | None:
    """Per-kernel cost [ns per particle] of the pair-force and gather+integrate passes."""
    import numba
    from primer.dem.forces import pair_forces
    from primer.dem.integrate import damping_window, gather_and_integrate
    sim = make_case(name)
    if sim is None:
        return None
    numba.set_num_threads(threads)
    sim.step(warmup)
    s, hdt = sim.state, 0.5 * sim.dt
    hw, margin = damping_window(sim.dt, float(np.sqrt((s.vel**2).sum(1).max())), sim.wall_speed, sim.average)
    calls = {
        "pair_forces": lambda: pair_forces(
            s.pos, s.vel, s.omg, s.force, s.torque, s.radius, s.mass, sim._inv_mass, sim._inv_inertia, hdt,
            s.nb_start, s.pair_i, s.nb_j, s.pair_flag, s.pair_hist, s.pair_ft, sim._acc, sim.mat,
            sim.normal_model,
            sim.rolling, sim.dt, hw, margin, sim.length, sim.periodic, sim.overlap_limit, sim.nsec, sim.rot,
            s.nb_m),
        "gather_and_integrate": lambda: gather_and_integrate(
            s.pos, s.vel, s.omg, s.force, s.torque, s.radius, s.mass, sim._inv_mass, sim._inv_inertia,
            s.ext_force, s.ext_torque, 0, sim.gravity, 0, sim._acc, sim.rolling, s.wall_flag, s.wall_hist,
            s.wall_force, sim.wp, sim.wflags,
            sim.mat, sim.normal_model, sim.dt, hdt, hw, margin, False, sim.lo, sim.length,
            sim.periodic, sim.overlap_limit),
    }
    out = dict(case=name, threads=threads)
    for key, f in calls.items():
        f()
        best = math.inf
        for _ in range(7):
            t0 = time.perf_counter()
            for _ in range(50):
                f()
            best = min(best, (time.perf_counter() - t0) / 50 / s.n * 1e9)
        out[key] = best
    return out


_STARTUP_CHILD = """
import time
t0 = time.perf_counter()
import sys
sys.path.insert(0, {here!r})
import dem
import primer.dem
t1 = time.perf_counter()
sim = dem.make_case("slab_phi010")
t2 = time.perf_counter()
sim.step(1)
t3 = time.perf_counter()
print(t1 - t0, t2 - t1, t3 - t2)
"""


def startup(runs: int = 2) -> list[dict]:
    """Seconds from launching a fresh Python to the end of the first step of the φ = 0.10 slab, in
    ``runs`` processes one after the other with a new, empty numba cache (``NUMBA_CACHE_DIR``): the
    first compiles and fills it (cold), the later ones load it (warm: the issue's target, <= 2 s).
    Total, and import / set-up (packing 8,440 spheres, list build) / first step as the child measured
    them."""
    import os
    import subprocess
    import tempfile
    code = _STARTUP_CHILD.format(here=str(Path(__file__).resolve().parent))
    out = []
    with tempfile.TemporaryDirectory(prefix="primer-numba-cache-") as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        for k in range(runs):
            t0 = time.perf_counter()
            res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, env=env)
            total = time.perf_counter() - t0
            imp, setup, first = map(float, res.stdout.split()[-3:])
            out.append(dict(run=k + 1, cache="cold" if k == 0 else "warm", seconds_to_first_step=total,
                            import_seconds=imp, setup_seconds=setup, first_step_seconds=first))
    return out


def load_average() -> str:
    """The machine's 1, 5 and 15-minute load averages now, as the ``host`` of a measurement file."""
    import os
    try:
        return "load average at start " + ", ".join(f"{x:.2f}" for x in os.getloadavg())
    except (AttributeError, OSError):
        return "not recorded"


def document(records: list[dict], settings: dict, label: str | None = None, note: str = "",
             host: str | None = None) -> dict:
    """The measurement file of a run (``records`` as :func:`bench_case` returns them): one set."""
    doc = page.new_file("dem", settings=settings,
                        method=f"full runs: {settings['warmup']:,} warm-up + {settings['steps']:,} timed steps")
    doc["host"] = host or load_average()
    doc["entries"] = [{"label": label or doc["commit"] or "unlabelled", "note": note, "records": records}]
    return doc


def startup_document(runs: list[dict], host: str | None = None, note: str = "") -> dict:
    """The measurement file of ``--startup`` (``runs`` as :func:`startup` returns them)."""
    doc = page.new_file("dem_startup", method="benchmarks/dem.py --startup: fresh processes with a new, empty "
                        "numba cache, launch to the end of the first step of the φ = 0.10 slab")
    doc.update(host=host or load_average(), note=note, runs=runs)
    return doc


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--steps", type=int, default=10_000)
    ap.add_argument("--warmup", type=int, default=2_000)
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--cases", nargs="+", default=list(CASES))
    ap.add_argument("--json", type=Path, default=None,
                    help="write a measurement file for the benchmarks page (benchmarks/results/dem-DATE.json)")
    ap.add_argument("--label", default=None, help="the set's name on the page (default: the git commit)")
    ap.add_argument("--note", default="", help="what changed since the last measurement, what it bought")
    ap.add_argument("--host", default=None, help="how busy the machine was (default: its load average at start)")
    ap.add_argument("--kernels", action="store_true", help="time the two kernels separately instead")
    ap.add_argument("--startup", action="store_true",
                    help="time a fresh process from launch to its first DEM step instead (target <= 2 s warm)")
    args = ap.parse_args(argv)
    if args.json and args.kernels:
        ap.error("--json writes the timed runs or --startup, not --kernels")
    host = args.host or load_average()
    if args.startup:
        recs = startup(3)
        print(f"{'run':>3s} {'cache':>5s} {'to first step [s]':>18s} {'import':>7s} {'set-up':>7s} {'1st step':>9s}")
        for r in recs:
            print(f"{r['run']:3d} {r['cache']:>5s} {r['seconds_to_first_step']:18.2f} {r['import_seconds']:7.2f} "
                  f"{r['setup_seconds']:7.2f} {r['first_step_seconds']:9.3f}")
        if args.json:
            page.write(args.json, startup_document(recs, host=host, note=args.note))
        return recs
    if args.kernels:
        for case in args.cases:
            for th in args.threads:
                rec = time_kernels(case, th)
                if rec:
                    print(f"{case:14s} thr={th}  pair_forces {rec['pair_forces']:7.1f} ns/p   "
                          f"gather_and_integrate {rec['gather_and_integrate']:7.1f} ns/p", flush=True)
        return []
    records = []
    print(f"{'case':14s} {'phi':>6s} {'N':>7s} {'thr':>4s} {'cont/p':>7s} {'ns/p-step':>10s} {'speedup':>8s} "
          f"{'host':>5s}  {'chunks min/median/max':>21s}")
    for case in args.cases:
        base = None
        for th in args.threads:
            rec = bench_case(case, th, args.steps, args.warmup)
            if rec is None:
                break
            if base is None:
                base = rec["ns_per_particle_step"]
            rec["speedup"] = base / rec["ns_per_particle_step"]
            records.append(rec)
            print(f"{case:14s} {rec['phi']:6.3f} {rec['n_particles']:7d} {th:4d} "
                  f"{rec['contacts_per_particle']:7.2f} {rec['ns_per_particle_step']:10.1f} {rec['speedup']:8.2f} "
                  f"{rec['host_speedup']:5.2f}  {'/'.join(f'{v:.1f}' for v in rec['ns_per_particle_step_chunks']):>21s}",
                  flush=True)
    if args.json:
        settings = dict(steps=args.steps, warmup=args.warmup, threads=args.threads, cases=args.cases)
        page.write(args.json, document(records, settings, label=args.label, note=args.note, host=host))
    return records


if __name__ == "__main__":
    main()
