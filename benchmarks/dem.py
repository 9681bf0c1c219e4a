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
    python benchmarks/dem.py --baseline main --repeats 5 --cases slab_phi010 dense_phi058
    python benchmarks/dem.py --baseline HEAD --steps 20 --warmup 5 --cases slab_phi010 --repeats 2   # smoke test
    python benchmarks/dem.py --baseline main --cache-dir ~/.cache/primer-ab --cases slab_phi010   # caches kept

``--baseline REV`` compares the working tree (with its uncommitted changes) against git revision REV in
one invocation: it copies the files of REV into a temporary folder (``git archive``; removed at the
end, also on Ctrl-C), warms a numba cache for each side once (every case built and stepped on every
thread count, in a fresh process per side), then runs ``--repeats`` rounds (default 3). A round times
every case and thread count with the baseline, then the working tree, each run in its own fresh process
whose ``PYTHONPATH`` is its tree and whose ``NUMBA_CACHE_DIR`` is its own, so the two runs of a pair are
next to each other in time. The cases and the timing are this file's; only ``primer`` comes from REV, so
a revision whose primer lacks a feature a case uses stops the run before any timing with a message naming
the side, the case and the missing piece. It prints, per case and thread count, each side's ns per
particle-step (median and range over the rounds) and the ratio now / baseline of each round with its
median and range. On a noisy, shared machine the ratios of one invocation are the figures that count,
not the absolute times. Compiling both sides into empty caches takes minutes (most of a short run):
``--cache-dir DIR`` keeps the copy of REV and the two caches in DIR for the next invocation (primer
drops a cache whose sources changed). With ``--json`` the run is one set of ``"method": "interleaved
A/B"`` (the baseline's records as ``before``, the ratios in the working tree's records; the page's
``dem_ab`` table).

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
import statistics
import subprocess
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
    from primer.dem.records import External
    sim = make_case(name)
    if sim is None:
        return None
    numba.set_num_threads(threads)
    sim.step(warmup)
    s, hdt = sim.state, 0.5 * sim.dt
    hw, margin = damping_window(sim.dt, float(np.sqrt((s.vel**2).sum(1).max())), sim.wall_speed, sim.average)
    box = sim._box()
    calls = {
        "pair_forces": lambda: pair_forces(sim._particles(), sim._pairs(), sim.model, hdt, sim.dt, hw, margin, box,
                                           sim.overlap_limit),
        "gather_and_integrate": lambda: gather_and_integrate(
            sim._particles(), External(s.ext_force, s.ext_torque, 0, sim.gravity, 0), sim._pairs(), sim._walls(), sim.wall_model,
            sim.dt, hdt, hw, margin, False, box, sim.overlap_limit, np.zeros((0, 4))),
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


# --- --baseline REV: the same cases with the primer of a git revision, interleaved ---------------------

ROOT = Path(__file__).resolve().parents[1]
SIDES = ("baseline", "now")
_RESULT = "@@dem-ab-result "           # the child's one line of results on stdout (JSON follows)

_AB_CHILD = """
import json, sys
sys.path.insert(0, {bench!r})
import dem
dem._ab_child(json.loads(sys.argv[1]))
"""


class BaselineError(RuntimeError):
    """A side of ``--baseline`` cannot run a case (a revision without a feature the case uses, a bad revision)."""


def ab_schedule(cases, threads, repeats: int) -> list[tuple[int, str, int, str]]:
    """The runs of ``--baseline`` in the order they happen, ``(round, case, threads, side)``: in each round,
    for each case and thread count, the baseline then the working tree, each in its own fresh process, so
    that the two runs of a pair are next to each other in time (A B A B ...)."""
    if repeats < 1:
        raise ValueError(f"repeats = {repeats!r} is not allowed: use 1 or more rounds")
    return [(k, c, t, side) for k in range(repeats) for c in cases for t in threads for side in SIDES]


def spread(xs) -> dict:
    """Median, minimum and maximum of ``xs``."""
    xs = list(xs)
    if not xs:
        raise ValueError("spread of no values")
    return dict(median=statistics.median(xs), min=min(xs), max=max(xs))


def ratio_stats(baseline, now) -> dict:
    """The ratio now / baseline of each round (the two lists in round order) with its median and range."""
    baseline, now = list(baseline), list(now)
    if not baseline or len(baseline) != len(now):
        raise ValueError(f"ratio of {len(now)} runs to {len(baseline)}: one pair of runs per round is needed")
    if min(baseline) <= 0 or min(now) <= 0:
        raise ValueError("ratio of non-positive times")
    ratios = [n / b for b, n in zip(baseline, now)]
    return dict(ratios=ratios, **spread(ratios))


def resolve_rev(rev: str, repo: Path = ROOT) -> str:
    """The full commit hash of git revision ``rev`` in ``repo``; :class:`BaselineError` if there is none."""
    try:
        out = subprocess.run(["git", "-C", str(repo), "rev-parse", "--verify", "--quiet", f"{rev}^{{commit}}"],
                             capture_output=True, text=True)
    except OSError as e:
        raise BaselineError(f"--baseline {rev}: git could not be run ({e})") from None
    if out.returncode or not out.stdout.strip():
        raise BaselineError(f"--baseline {rev}: not a commit of the repository at {repo} "
                            f"(git rev-parse: {out.stderr.strip() or 'unknown revision'})")
    return out.stdout.strip()


def export_tree(commit: str, dest: Path, repo: Path = ROOT) -> Path:
    """A clean copy of the files of ``commit`` in ``dest`` (``git archive | tar -x``: no worktree is
    registered in the repository, nothing to prune if the run is killed)."""
    dest.mkdir(parents=True)
    arch = subprocess.Popen(["git", "-C", str(repo), "archive", "--format=tar", commit], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE)
    tar = subprocess.run(["tar", "-x", "-C", str(dest)], stdin=arch.stdout, capture_output=True)
    arch.stdout.close()
    err = arch.stderr.read().decode(errors="replace")
    arch.stderr.close()
    if arch.wait() or tar.returncode:
        raise BaselineError(f"git archive {commit[:12]} | tar -x failed: {err.strip()} "
                            f"{tar.stderr.decode(errors='replace').strip()}")
    return dest


def _jsonable(o):
    if hasattr(o, "item"):              # numpy scalars
        return o.item()
    raise TypeError(f"not JSON: {type(o).__name__}")


def _ab_child(spec: dict) -> None:
    """One run of ``--baseline`` in a fresh process (see :func:`run_child`): ``warm`` builds every case and
    steps it on every thread count (numba compiles into this side's cache), ``time`` is one
    :func:`bench_case`. Prints one result line; a failure is reported as ``error`` with the stage."""
    import json
    import traceback
    stage = "import primer"
    try:
        import primer
        where = Path(primer.__file__).resolve().parent.parent
        if where != Path(spec["tree"]).resolve():
            raise RuntimeError(f"primer was imported from {where}, not from {spec['tree']}")
        import numba
        if spec["mode"] == "warm":
            skipped = []
            for case in spec["cases"]:
                stage = f"set up case {case}"
                sim = make_case(case)
                if sim is None:
                    skipped.append(case)
                    continue
                for th in spec["threads"]:
                    stage = f"step case {case} on {th} thread(s)"
                    numba.set_num_threads(th)
                    sim.step(2)
            if max(spec["threads"]) > 1:
                stage = "host speed-up probe"
                host_speedup(max(spec["threads"]))
            result = {"skipped": skipped}
        else:
            stage = f"time case {spec['case']} on {spec['threads']} thread(s)"
            rec = bench_case(spec["case"], spec["threads"], spec["steps"], spec["warmup"])
            if rec is None:
                raise RuntimeError(f"case {spec['case']} has no data here")
            result = {"record": rec}
    except Exception as e:          # reported to the parent, which names the side and the revision
        traceback.print_exc()
        print(_RESULT + json.dumps({"error": f"{type(e).__name__}: {e}", "stage": stage}), flush=True)
        sys.exit(1)
    print(_RESULT + json.dumps(result, default=_jsonable), flush=True)


def run_child(side: str, tree: Path, cache: Path, spec: dict, who: str) -> dict:
    """Run :func:`_ab_child` with ``spec`` in a fresh Python importing primer from ``tree`` only
    (``PYTHONPATH``, working directory) with its own numba cache ``cache``; the harness (cases, timing) is
    this file. Returns its result; :class:`BaselineError` naming ``who`` and the stage if it failed."""
    import json
    import os
    env = dict(os.environ, PYTHONPATH=str(tree), NUMBA_CACHE_DIR=str(cache))
    threads = spec["threads"] if isinstance(spec["threads"], list) else [spec["threads"]]
    if max(threads) > (os.cpu_count() or 1):            # numba allows more threads than cores if asked
        env["NUMBA_NUM_THREADS"] = str(max(threads))
    code = _AB_CHILD.format(bench=str(Path(__file__).resolve().parent))
    out = subprocess.run([sys.executable, "-c", code, json.dumps(dict(spec, tree=str(tree)))], cwd=tree, env=env,
                         capture_output=True, text=True)
    lines = [ln for ln in out.stdout.splitlines() if ln.startswith(_RESULT)]
    res = json.loads(lines[-1][len(_RESULT):]) if lines else None
    if res is None or "error" in res or out.returncode:
        if res and "error" in res:
            why = f"{res['error']} (at: {res['stage']})"
        else:
            why = f"the process ended with code {out.returncode} and no result:\n{out.stderr[-2000:]}"
        hint = ""
        if side == "baseline":
            hint = ("\nThe cases and the timing are those of this benchmarks/dem.py; only primer comes from the "
                    "baseline. A revision whose primer lacks a feature a case uses cannot run that case: "
                    "choose a later revision, or leave the case out (--cases).")
        verb = "warm its numba cache" if spec["mode"] == "warm" else "be timed"
        raise BaselineError(f"{who} cannot {verb}: {why}{hint}")
    return res


def _kept_tree(commit: str, folder: Path) -> Path:
    """The copy of ``commit`` kept in ``folder`` (``--cache-dir``), exported once (atomically: a copy
    interrupted half-way is never taken for a whole one)."""
    import shutil
    import tempfile
    tree = folder / f"tree-{commit[:12]}"
    if not tree.is_dir():
        folder.mkdir(parents=True, exist_ok=True)
        part = Path(tempfile.mkdtemp(prefix=f"tree-{commit[:12]}-", dir=folder))
        try:
            export_tree(commit, part / "t")
            (part / "t").rename(tree)
        finally:
            shutil.rmtree(part, ignore_errors=True)
    return tree


def ab_run(rev: str, cases, threads, steps: int, warmup: int, repeats: int, runner=run_child,
           log=print, cache_dir: Path | None = None) -> dict:
    """``--baseline REV``: warm each side's numba cache once, then the runs of :func:`ab_schedule`, each in
    a fresh process (``runner``, :func:`run_child`). The copy of ``REV`` and both caches are in one
    temporary folder removed at the end, also on Ctrl-C; with ``cache_dir`` they are kept there instead
    (``tree-COMMIT``, ``numba-baseline-COMMIT``, ``numba-now``) for the next invocation. Returns the
    settings and, per case and thread count, the ns per particle-step of each side by round and the ratios."""
    import contextlib
    import tempfile
    commit = resolve_rev(rev)
    now_commit = page.commit()
    who = {"baseline": f"the baseline {rev} ({commit[:9]})", "now": f"the working tree ({now_commit})"}
    runs = {}
    with contextlib.ExitStack() as stack:
        if cache_dir is None:
            tmp = Path(stack.enter_context(tempfile.TemporaryDirectory(prefix="primer-dem-ab-")))
            trees = {"baseline": export_tree(commit, tmp / "baseline"), "now": ROOT}
            caches = {side: tmp / f"numba-cache-{side}" for side in SIDES}
        else:
            cache_dir = Path(cache_dir).resolve()
            trees = {"baseline": _kept_tree(commit, cache_dir), "now": ROOT}
            caches = {"baseline": cache_dir / f"numba-baseline-{commit[:12]}", "now": cache_dir / "numba-now"}
        skipped = set()
        for side in SIDES:
            log(f"warming {who[side]}: numba cache {caches[side]}", flush=True)
            res = runner(side, trees[side], caches[side],
                         dict(mode="warm", cases=list(cases), threads=list(threads)), who[side])
            skipped |= set(res.get("skipped") or [])
        for case in skipped:
            log(f"[skip] {case}: its data is missing (both sides skip it)", flush=True)
        cases = [c for c in cases if c not in skipped]
        for k, case, th, side in ab_schedule(cases, threads, repeats):
            rec = runner(side, trees[side], caches[side],
                         dict(mode="time", case=case, threads=th, steps=steps, warmup=warmup), who[side])["record"]
            runs.setdefault((case, th), {s: [] for s in SIDES})[side].append(rec)
            log(f"round {k + 1}/{repeats}  {case:14s} thr={th}  {side:8s} {rec['ns_per_particle_step']:8.1f} "
                f"ns/p-step  host {rec['host_speedup']:.2f}", flush=True)
    results = []
    for (case, th), sides in runs.items():
        ns = {s: [r["ns_per_particle_step"] for r in sides[s]] for s in SIDES}
        results.append(dict(case=case, threads=th, runs=sides, ns=ns,
                            ratio=ratio_stats(ns["baseline"], ns["now"])))
    return dict(baseline=rev, baseline_commit=commit, commit=now_commit, repeats=repeats, steps=steps,
                warmup=warmup, cases=list(cases), threads=list(threads), skipped=sorted(skipped), results=results)


def _mmm(d: dict, digits: int = 1) -> str:
    return f"{d['median']:.{digits}f} ({d['min']:.{digits}f}–{d['max']:.{digits}f})"


def ab_table(ab: dict) -> str:
    """The printed summary of :func:`ab_run`."""
    lines = [f"A/B: now = working tree ({ab['commit']}), baseline = {ab['baseline']} ({ab['baseline_commit'][:9]}); "
             f"{ab['repeats']} round(s) of {ab['warmup']:,} warm-up + {ab['steps']:,} timed steps, each run in a "
             f"fresh process, interleaved",
             f"{'case':14s} {'thr':>3s}  {'baseline ns/p-step':>22s}  {'now ns/p-step':>22s}  "
             f"{'now/baseline: median (min–max)':>31s}  per round"]
    for r in ab["results"]:
        rat = r["ratio"]
        lines.append(f"{r['case']:14s} {r['threads']:3d}  {_mmm(spread(r['ns']['baseline'])):>22s}  "
                     f"{_mmm(spread(r['ns']['now'])):>22s}  {_mmm(rat, 3):>31s}  "
                     + " ".join(f"{x:.3f}" for x in rat["ratios"]))
    return "\n".join(lines)


def _ab_record(recs: list[dict], ns: list[float]) -> dict:
    first, s = recs[0], spread(ns)
    return dict(case=first["case"], phi=first["phi"], n_particles=first["n_particles"], threads=first["threads"],
                steps=first["steps"], warmup=first["warmup"], runs=len(ns),
                ns_per_particle_step=s["median"], ns_per_particle_step_range=[s["min"], s["max"]],
                ns_per_particle_step_runs=ns,
                contacts_per_particle=statistics.median(r["contacts_per_particle"] for r in recs),
                host_speedup=min(r["host_speedup"] for r in recs))


def ab_document(ab: dict, label: str | None = None, note: str = "", host: str | None = None) -> dict:
    """The measurement file of ``--baseline`` (``ab`` as :func:`ab_run` returns it): one set with
    ``method`` ``"interleaved A/B"``, the baseline's records as ``before`` and the working tree's as
    ``records``, each with the median and range over the rounds; the working tree's records carry the
    ratio now / baseline of each round (``ratio_to_baseline``), its median and its range."""
    settings = {k: ab[k] for k in ("steps", "warmup", "threads", "cases", "baseline", "repeats")}
    doc = page.new_file("dem", settings=settings,
                        method=f"interleaved A/B against {ab['baseline']} ({ab['baseline_commit'][:9]}): "
                               f"{ab['repeats']} rounds, each of the baseline then the working tree per case and "
                               f"thread count, every run a fresh process with its own numba cache (warmed once); "
                               f"{ab['warmup']:,} warm-up + {ab['steps']:,} timed steps per run")
    doc["host"] = host or load_average()
    doc["commit"] = ab["commit"]                # the working tree as it was timed (at the start)
    before, records = [], []
    for r in ab["results"]:
        before.append(_ab_record(r["runs"]["baseline"], r["ns"]["baseline"]))
        rec = _ab_record(r["runs"]["now"], r["ns"]["now"])
        rat = r["ratio"]
        rec.update(ratio_to_baseline=rat["ratios"], ratio_median=rat["median"], ratio_range=[rat["min"], rat["max"]])
        records.append(rec)
    doc["entries"] = [{"label": label or doc["commit"] or "working tree", "note": note,
                       "method": "interleaved A/B", "baseline": ab["baseline"],
                       "baseline_commit": ab["baseline_commit"], "records": records, "before": before}]
    return doc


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


def check_args(ap: argparse.ArgumentParser, args) -> None:
    """The options' values and combinations (``ap.error``, exit code 2, if one is not allowed)."""
    if args.json and args.kernels:
        ap.error("--json writes the timed runs or --startup, not --kernels")
    if args.steps < 1 or args.warmup < 0:
        ap.error(f"--steps {args.steps} --warmup {args.warmup}: use at least one timed step and no negative warm-up")
    if min(args.threads) < 1:
        ap.error(f"--threads {' '.join(map(str, args.threads))}: use thread counts of 1 or more")
    for name in ("cases", "threads"):
        values = getattr(args, name)
        if len(set(values)) != len(values):
            ap.error(f"--{name} {' '.join(map(str, values))}: each at most once")
    if args.baseline is None:
        for name in ("repeats", "cache_dir"):
            if getattr(args, name) is not None:
                ap.error(f"--{name.replace('_', '-')} belongs to --baseline REV: give --baseline too")
        return
    if args.kernels or args.startup:
        ap.error("--baseline times the full runs; it does not combine with --kernels or --startup")
    if not args.baseline.strip() or args.baseline.startswith("-"):
        ap.error(f"--baseline {args.baseline!r}: give a git revision (a commit, branch or tag)")
    if args.repeats is None:
        args.repeats = 3
    if args.repeats < 1:
        ap.error(f"--repeats {args.repeats}: use 1 or more rounds (2 or more to see a spread)")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--steps", type=int, default=10_000)
    ap.add_argument("--warmup", type=int, default=2_000)
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--cases", nargs="+", default=list(CASES), choices=list(CASES), metavar="CASE",
                    help=f"the cases to run (default: all of {', '.join(CASES)})")
    ap.add_argument("--json", type=Path, default=None,
                    help="write a measurement file for the benchmarks page (benchmarks/results/dem-DATE.json)")
    ap.add_argument("--label", default=None, help="the set's name on the page (default: the git commit)")
    ap.add_argument("--note", default="", help="what changed since the last measurement, what it bought")
    ap.add_argument("--host", default=None, help="how busy the machine was (default: its load average at start)")
    ap.add_argument("--kernels", action="store_true", help="time the two kernels separately instead")
    ap.add_argument("--startup", action="store_true",
                    help="time a fresh process from launch to its first DEM step instead (target <= 2 s warm)")
    ap.add_argument("--baseline", metavar="REV", default=None,
                    help="also time the cases with the primer of git revision REV, interleaved with the working "
                         "tree's in fresh processes, and print the ratio now / baseline per round")
    ap.add_argument("--repeats", type=int, default=None,
                    help="rounds of --baseline (one run of each side per case and thread count; default 3)")
    ap.add_argument("--cache-dir", type=Path, default=None, metavar="DIR",
                    help="keep the copy of REV and both numba caches in DIR for the next --baseline run "
                         "(default: a temporary folder, removed at the end)")
    args = ap.parse_args(argv)
    check_args(ap, args)
    host = args.host or load_average()
    if args.baseline:
        import signal
        # SIGTERM as an exception too, so that the temporary copy of REV is removed (Ctrl-C already is one)
        old = signal.signal(signal.SIGTERM, lambda *_: sys.exit(128 + signal.SIGTERM))
        try:
            ab = ab_run(args.baseline, args.cases, args.threads, args.steps, args.warmup, args.repeats,
                        cache_dir=args.cache_dir)
        except BaselineError as e:
            sys.exit(f"dem.py --baseline: {e}")
        finally:
            signal.signal(signal.SIGTERM, old)
        print()
        print(ab_table(ab))
        if args.json:
            page.write(args.json, ab_document(ab, label=args.label, note=args.note, host=host))
        return ab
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
