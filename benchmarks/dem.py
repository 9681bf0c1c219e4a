"""DEM speed benchmark: ns per particle-step of the periodic sheared slab (issue 4).

Cases (all r = 100 µm, ρ = 1000 kg/m³, ν = 0.33, e = 0.9, μ = 0.3, skin 0.3 r, top wall at U = 0.05 m/s):

* ``slab_phi010``: L = 26.59 mm, H = 0.5 mm, N = 8,440 (φ = 0.10), E = 3e9 Pa, dt = 1e-7 s;
* ``slab_phi030``: same box, N = 25,300 (φ = 0.30);
  both from a seeded RSA packing with random initial speeds ~0.01 m/s (Gaussian components, σ = 0.01/√3);
* ``dense_phi058``: the state ``../shared/benchmarks/slab_dense_phi058.txt`` (25,000 spheres, L = 19.00 mm),
  E = 5e6 Pa, dt = 7.788e-7 s, at rest; skipped with a message if the file is absent.

Each case: ``--warmup`` steps (default 2,000), then ``--steps`` timed steps (default 10,000), for 1 and 2
threads (``numba.set_num_threads``). The timed loop is ``Simulation.step`` in chunks of 1,000 steps
(Python overhead per chunk is negligible). ``--json FILE`` writes one record per case and thread count.
The ``host`` column is the speed-up of a compute-only parallel loop measured just before and just
after each multi-thread run (the lower of the two): about 2.0 when the machine gives this process
both cores, lower when another job or the hypervisor takes one. Read a two-thread result against it.
The last column gives the fastest, median and slowest chunk of 1,000 steps of the timed run: a wide
spread is the host, not the code (the figure that counts is still the whole run, ``ns/p-step``).

Usage::

    python benchmarks/dem.py                          # full benchmark (several minutes)
    python benchmarks/dem.py --steps 1000 --warmup 200 --cases slab_phi010
    python benchmarks/dem.py --json dem.json
    python benchmarks/dem.py --startup                # launch to first step, fresh processes (<= 2 s warm)

``--startup`` (issue target: a second start begins stepping within 2 s): with a fresh numba cache,
cold 30-35 s (compiling), warm 0.71-0.81 s (import 0.25, packing and list 0.30, first step 0.02).
It found that under ``NUMBA_CACHE_DIR`` the second process threw the first one's cache away (the
stale-cache guard had no stamp there yet) and compiled again: 37 s; fixed in ``_cacheguard``.

What each optimisation bought — measured, one thread, ns per particle-step. The machine is shared with
another developer's jobs (load average 1.5–4.6 during these runs), so single numbers scatter by up to
±30 %; kernel times are the minimum of 7 repetitions of 50 calls (``--kernels``: times
``forces.pair_forces`` and ``integrate.gather_and_integrate`` separately on the benchmark states).

==========================================================  ==========  ==========  ===========
change                                                       φ=0.10      φ=0.30      dense 0.58
==========================================================  ==========  ==========  ===========
v0: one @njit loop over steps, sorted half Verlet list,        26.5        46.4        242.7
    per-pair forces + reverse-CSR gather (race-free), gather
    fused with both half kicks, drift and skin check, spatial
    sort; LIGGGHTS half-step damping velocity (1,000 steps)
v1: + full-step velocity prediction stored in two extra        ~38 (load)    –         ~340 (load)
    (N,3) arrays (accuracy, see lesson 5): gather 18.5 ns
v2: contact law arithmetic: gamma_t = gamma_n sqrt(4G*/Y*)       –           –     pair kernel
    (one sqrt fewer), Coulomb test on squares, history                                205 -> 121
    re-projection with one sqrt (results equal to ~1e-16,                             (partly load)
    golden files unchanged)
v3: prediction computed on the fly from F_old (no extra       gather 18.2      –     gather 88 -> 88
    arrays), force+torque of a pair in one (P,6) row,           -> 16.7
    external force / gravity read only when present
v4: wall contact only after a cheap distance test (inlined;   gather 16.7      –     unchanged
    an out-of-line call cost +32 ns in the dense gather and      -> 13.2
    was reverted)
tried: serial (non-prange) copies of the kernels for one       -2 ns         –       < 1 %
    thread — not kept (doubles compile time)
session 1 final (10,000 timed steps after 2,000 warm-up)      23.6        45.7        249.5
---- session 2, on an idle machine; kernel figures from ``--kernels`` (pair / gather) ----------------
baseline re-measured (TBB threading layer, the default here)    25.3        46.2        241.5
                                                               (2 thr 33.5) (2 thr 31.9) (2 thr 129.8)
v5: pair kernel as a flat loop over pair slots instead of      pair 4.0    pair 14.2   pair 122
    rows of particles (no inner loop of varying length: its      -> 1.4      -> 5.4      -> 114
    exit mispredicted once per particle)
v6: gather: one loop over a "member slot" list (p as first     gather 13.6 gather 24.5  gather ~88
    member, ~p as second, sign decoded without a branch)         -> 11.5     -> 19.1     (unchanged)
    instead of a forward and a reverse loop; wall tests in a
    bit mask (one predictable branch when no wall is near)
v7: numba threading layer OpenMP first (primer._threads):      17.5        29.3        236.5
    a parallel region starts in ~6 µs (TBB: 18 µs on one      (2 thr 9.0)  (2 thr 15.5) (2 thr 127.3)
    thread, 160 µs on two)
v8: dense gather sums every slot without testing its flag     unchanged   unchanged   196.6
    (slots out of contact hold zeros; used when >= 1/4 of                              (2 thr 109.1)
    slots touch): the flag test, true for ~60 %, mispredicted:
    gather 91 -> 57
v9: rebuild trigger sum(dt max|v|) > skin/2 instead of a        14.8        25.1        see final
    per-particle check against stored build positions;        (2 thr 7.9)  (2 thr 14.5)
    32-bit slot indices (no measurable change alone)
final, idle machine (2,000 + 10,000 steps; two threads in     15.6        24.8        192.7
    brackets). All full runs of this code scatter:          (2 thr 8.7)  (2 thr 14.0) (2 thr 104.3)
    φ = 0.10 one thread 14.8-16.2, speed-up 1.18-2.02x (8
    runs); φ = 0.30 24.8-25.7, 1.72-1.90x (5); dense one
    thread 192.7-235.5 (7), two 102.0-129.8 (5 of 10 <= 105)
tried, no gain: the four per-particle constants of a pair in one (N, 4) row (dense pair kernel 116 ->
    114, noise); branch-free Coulomb cap with selects (132 -> 132); history re-projection with
    |h_proj|^2 = |h|^2 - (h.n)^2 (-2 %, not bit-identical: not kept)
---- session 3; the host is noisy again, so the figures for a change are an in-process A/B: ----------
     both versions imported side by side, 12 alternating rounds of 100 steps, minimum of each
v10: normal damping averaged over the step (accuracy: the     unchanged   unchanged   pair kernel
    restitution error becomes second order, lesson 5)                                 +2 (~+1 %)
v11: pair forces summed per particle in the pair pass: the      15.8        26.7        194.7
    rows are cut into 2 fixed blocks of particles, each        -> 15.1     -> 21.0     -> 189.0
    adding into its own (N, 6) array, which the integrator   (2 thr 9.1   (2 thr 13.7  (2 thr 99.8
    sums in block order (no member-slot list): gather           -> 8.3)     -> 11.0)    -> 97.1)
    dense 60 -> 31, phi 0.30 18.3 -> 10.8; the pair kernel
    pays ~17 for the scattered adds into the second member
v12: history rotation without the square root when the       unchanged   unchanged   190.7
    tilt is below 1e-4 rad (1 + x/2, within half an ulp)                              -> 185.6
                                                                                    (2 thr 98.4
                                                                                     -> 94.7)
final, 7 full runs (2,000 + 10,000 steps) on the noisy      14.8-17.3   20.8-29.7   185.8-195.6
    host (two threads in brackets). Speed-ups: φ = 0.10       (8.0-15.1)  (10.8-13.8) (95.5-108.9)
    1.00-2.06 (>= 1.8 in 5 of 7), φ = 0.30 1.56-2.39 (6 of
    7), dense <= 105 in 6 of 7. The host column (added for
    runs 6-7) shows why: 1.92-1.99 in every run that met
    all targets, 1.25 in the one that did not; a probe run
    alone every few seconds gave 1.15-2.02 on the "idle" VM
---- session 4, a fresh machine, code as v12 (the chunk column added): eight full runs ---------------
eight full runs (2,000 + 10,000 steps), one thread         15.0-21.6   20.1-22.7   181.0-186.1
    (two threads in brackets); φ = 0.10 one thread <= 18     (8.1-11.2)  (10.5-12.1) (92.9-101.5)
    in 6 of 8 (15.0-15.6; the two misses, 18.3 and 21.6,
    came before the chunk column); speed-ups φ = 0.10
    1.53-2.09 (>= 1.8 in 6 of 8, the misses with host 1.51
    and 1.47), φ = 0.30 1.83-1.95 (8 of 8), dense 1.83-1.97
    with two threads <= 105 in 8 of 8
tried, no gain: register sums for the first member of a run of slots (a flush per particle: phi 0.30
    pair kernel 7 -> 16); the accumulators padded to a 64-byte row; clearing them only where nonzero;
    writing the per-pair force array (kept for outputs) on the last step of a call only (-1 ns);
    numba error_model="numpy" on the kernels (no change; the Python model also caught a 0/0 in a test)
==========================================================  ==========  ==========  ===========

What limits two threads in the dilute cases: a fixed ~10 µs per step (two parallel regions, each
~3-6 µs to start and join with OpenMP on two threads; measured with 48-191 particles), against a
step of ~75 µs at φ = 0.10. One region per step would need the pair forces and the gather fused,
which a race-free half list does not allow without double-buffering the whole state.

Where the dense case spends its time (one thread, per particle-step, after v9): pair kernel ~130 ns
(the tangential model ~65 of it, the Coulomb cap with its square root and two divisions ~37, the
history re-projection ~14), gather + integrate ~64 ns, list rebuilds ~1 %. All results of v5-v9 are
bit-identical to v4 (checked on 300 steps of the dense and φ = 0.30 cases). After v12: pair kernel
~135 ns (of it ~17 the adds into the accumulators, ~4 the step-averaged damping, ~5 the history
rotation), gather + integrate ~31 ns. v11 and v12 change results at round-off (sums in another order,
1 + x/2 for the square root); they remain bit-identical between one and two threads and between
any two skins (tests).

Two threads need an idle machine: with the second core busy, every parallel region waits for a
descheduled thread (in session 1, under load, two threads were 5-7x *slower* with TBB);
``OMP_WAIT_POLICY=PASSIVE`` keeps two threads from being slower than one on a busy machine. Repeated
two-thread runs on the idle machine scatter by ~10 % (φ = 0.30: 1.73-1.89x); the ``host`` column
tells a slow run from a busy host.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
import warnings
from pathlib import Path

import numpy as np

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


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--steps", type=int, default=10_000)
    ap.add_argument("--warmup", type=int, default=2_000)
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--cases", nargs="+", default=list(CASES))
    ap.add_argument("--json", type=Path, default=None)
    ap.add_argument("--kernels", action="store_true", help="time the two kernels separately instead")
    ap.add_argument("--startup", action="store_true",
                    help="time a fresh process from launch to its first DEM step instead (target <= 2 s warm)")
    args = ap.parse_args(argv)
    if args.startup:
        recs = startup(3)
        print(f"{'run':>3s} {'cache':>5s} {'to first step [s]':>18s} {'import':>7s} {'set-up':>7s} {'1st step':>9s}")
        for r in recs:
            print(f"{r['run']:3d} {r['cache']:>5s} {r['seconds_to_first_step']:18.2f} {r['import_seconds']:7.2f} "
                  f"{r['setup_seconds']:7.2f} {r['first_step_seconds']:9.3f}")
        if args.json:
            args.json.write_text(json.dumps(recs, indent=2))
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
        args.json.write_text(json.dumps(records, indent=2))
    return records


if __name__ == "__main__":
    main()
