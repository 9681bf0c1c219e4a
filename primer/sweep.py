r"""``primer sweep``: a grid of coupled rheometer cases (φ × γ̇_R × seed × model options), resumable,
on local processes or on a Dask distributed cluster.

The grid is a TOML file:

    phi = [0.0, 0.1, 0.3]          # particle volume fraction [-]
    shear_rate = [20, 60, 100]     # rim shear rate γ̇_R [1/s]
    seed = [0, 1]                  # packing seeds (default [0])
    t_end = 0.05                   # any SuspensionCase field, a scalar ...
    drag = ["di_felice", "stokes"] # ... or a list (one more axis of the grid)

    [run]
    out = "sweep-out"              # results folder (relative to the TOML file's folder)
    workers = 2                    # local processes (0: run in this process)
    scheduler = "tcp://host:8786"  # optional: run on this Dask cluster instead
    diffusion_times = 1.0          # no steady-state verdict before this many H²ρ/η ...
    strain_units = 20.0            # ... and this many rim strain units γ̇_R t (run_to_steady_state's defaults)
    history = false                # also store the torque history of every case
    carriers = false               # also the share of the torque the fluid and the particles carry across the gap
    verify = true                  # continue each steady case to twice its time: a verdict that moves searches on

    [rows.default]                 # optional: named variants, each crossed with the grid (lesson 11's atlas)
    [rows.centre]
    void_fraction = "centre"       # a row changes SuspensionCase fields from the grid's values
    note = "particle-centre void fraction"   # (a row's note is text for the reader, not a field)

The sweep runs the Cartesian product of every list (times every row, if there are rows), one
:func:`primer.coupling.rheometer.run_to_steady_state` per case, and writes one JSON file per case,
``case-<hash>.json``, where the hash is the SHA-256 of the case's fields (the
:class:`~primer.coupling.rheometer.SuspensionCase` fields not at their defaults, and φ and γ̇_R, as
canonical JSON): the same physical case always gets the same file name, and a field added later at
its default renames no earlier case. A case whose file exists is skipped, so rerunning an
interrupted sweep only runs what is missing. The workers return their results to this process, which
writes each file atomically (a temporary file renamed into place), so a crash loses only the cases still
running and never leaves a half-written result; a case that raises is reported (``summary.json``) and
retried on the next run. Dask workers therefore need no shared disk. With rows, a case at φ = 0 is the
row's pure fluid (:meth:`~primer.coupling.case.SuspensionCase.pure_fluid`): rows that change only the
particles share one.

Executors: ``concurrent.futures.ProcessPoolExecutor`` (``--workers N``) by default; with
``--scheduler ADDRESS`` a ``dask.distributed.Client(ADDRESS)`` is the executor (``client.submit`` and
``as_completed``; primer runs no scheduler of its own — start one with ``dask scheduler`` and
``dask worker ADDRESS``, or a ``LocalCluster``).
"""
from __future__ import annotations

import argparse
import dataclasses
import hashlib
import itertools
import json
import math
import os
import socket
import sys
import time
from pathlib import Path

from ._toml import tomllib

RESULT_PREFIX = "case-"
GRID_AXES_REQUIRED = ("phi", "shear_rate")
RUN_KEYS = {"out": str, "workers": int, "scheduler": str, "diffusion_times": float, "strain_units": float,
            "history": bool, "verify": bool, "carriers": bool}
CARRIER_EVERY = 5
"""With ``carriers``: the angular-momentum budget is sampled every this many coupling steps (its cost is a tenth
to a third of a step's; the samples are correlated over more steps than that anyway, and batch means take the
correlation into account)."""


class GridError(ValueError):
    """A grid file that does not describe a valid sweep (the message names the key and value)."""


def _case_fields() -> dict:
    from .coupling.rheometer import SuspensionCase
    return {f.name: f for f in dataclasses.fields(SuspensionCase)}


def _coerce(name: str, value, kind):
    """A TOML value as the type of the SuspensionCase field (so 0 and 0.0 give the same case and hash)."""
    kind = {"float": float, "float | None": float, "int": int, "str": str}.get(kind, kind) if isinstance(kind, str) else kind
    if kind is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise GridError(f"{name} = {value!r} is not allowed: it must be a number")
        return float(value)
    if kind is int:
        if isinstance(value, bool) or not (isinstance(value, int) or (isinstance(value, float) and value.is_integer())):
            raise GridError(f"{name} = {value!r} is not allowed: it must be an integer")
        return int(value)
    if kind is str:
        if not isinstance(value, str):
            raise GridError(f"{name} = {value!r} is not allowed: it must be a string")
        return value
    return value


@dataclasses.dataclass
class Sweep:
    """A parsed grid: the cases (SuspensionCase), where to write them and how to run them."""

    cases: list
    out: Path
    workers: int = 1
    scheduler: str | None = None
    diffusion_times: float = 1.0
    strain_units: float = 20.0
    history: bool = False
    axes: dict = dataclasses.field(default_factory=dict)
    verify: bool = True
    rows: dict = dataclasses.field(default_factory=dict)    # name -> the fields the row changes (empty: no rows)
    carriers: bool = False

    def row_case(self, row: str, **axes):
        """The case of ``row`` at the grid values ``axes`` (every axis named; φ = 0: the row's pure fluid)."""
        return _build_case(dict(axes) | self.rows[row], self.rows != {})


def _build_case(kw: dict, pure_fluid: bool):
    from .coupling.rheometer import SuspensionCase
    try:
        case = SuspensionCase(**kw)
    except (ValueError, TypeError) as e:
        raise GridError(f"case {kw}: {e}") from None
    return case.pure_fluid() if pure_fluid and case.phi == 0 else case


def _parse_rows(rows, fields: dict, axes: dict) -> dict:
    if not isinstance(rows, dict) or not all(isinstance(v, dict) for v in rows.values()):
        raise GridError("rows is not allowed as given: write each row as a table [rows.NAME] of field = value")
    out = {}
    for name, table in rows.items():
        changes = {}
        for key, value in table.items():
            if key == "note":
                continue
            if key not in fields:
                raise GridError(f"[rows.{name}] key {key!r} is not allowed: use a SuspensionCase field or note")
            if key in axes:
                raise GridError(f"[rows.{name}] key {key!r} is not allowed: it is an axis of the grid")
            changes[key] = _coerce(key, value, fields[key].type)
        out[name] = changes
    return out


def parse_grid(data: dict, base: Path = Path("."), *, quick: bool = False, seed: int | None = None) -> Sweep:
    """Build a :class:`Sweep` from the TOML dictionary ``data``; relative ``out`` is taken from ``base``.

    quick: every case gets t_end = min(t_end, 0.01 s) and mesh "M1"; seed: replaces the seed list by [seed].
    """
    from .coupling.rheometer import SuspensionCase

    fields = _case_fields()
    data = dict(data)
    run = data.pop("run", {})
    rows_table = data.pop("rows", None)
    if not isinstance(run, dict):
        raise GridError(f"run = {run!r} is not allowed: [run] must be a table")
    for key in run:
        if key not in RUN_KEYS:
            raise GridError(f"[run] key {key!r} is not allowed: use one of {sorted(RUN_KEYS)}")
        if RUN_KEYS[key] is bool and not isinstance(run[key], bool):
            raise GridError(f"{key} = {run[key]!r} is not allowed: use true or false")
    for key in GRID_AXES_REQUIRED:
        if key not in data:
            raise GridError(f"the grid needs {key} = [...] (missing)")
    axes = {}
    for key, value in data.items():
        if key not in fields:
            raise GridError(f"grid key {key!r} is not allowed: use a SuspensionCase field "
                            f"({', '.join(fields)}) or the [run] table")
        values = value if isinstance(value, list) else [value]
        if not values:
            raise GridError(f"{key} = [] is not allowed: give at least one value")
        kind = fields[key].type
        axes[key] = [_coerce(key, v, kind) for v in values]
    rows = {} if rows_table is None else _parse_rows(rows_table, fields, axes)
    axes.setdefault("seed", [0])
    if seed is not None:
        axes["seed"] = [int(seed)]
    if quick:
        axes["t_end"] = [min(t, 0.01) for t in axes.get("t_end", [SuspensionCase.t_end])]
        axes["mesh"] = ["M1"]
    if quick and rows:
        rows = {name: {k: v for k, v in changes.items() if k not in ("t_end", "mesh")} for name, changes in rows.items()}
    names = list(axes)
    cases, seen = [], set()
    for combo in itertools.product(*(axes[n] for n in names)):
        for changes in (rows or {None: {}}).values():
            case = _build_case(dict(zip(names, combo)) | changes, bool(rows))
            h = case_hash(case)
            if h not in seen:
                seen.add(h)
                cases.append(case)
    out = Path(run.get("out", "sweep-out"))
    if not out.is_absolute():
        out = Path(base) / out
    workers = _coerce("workers", run.get("workers", 1), int)
    if workers < 0:
        raise GridError(f"workers = {workers!r} is not allowed: it must be ≥ 0 (0 runs in this process)")
    rule = {}
    for key, default in (("diffusion_times", Sweep.diffusion_times), ("strain_units", Sweep.strain_units)):
        rule[key] = _coerce(key, run.get(key, default), float)
        if not (math.isfinite(rule[key]) and rule[key] >= 0):
            raise GridError(f"{key} = {rule[key]!r} is not allowed: it must be finite and ≥ 0")
    return Sweep(cases, out, workers, run.get("scheduler"), rule["diffusion_times"], rule["strain_units"],
                 bool(run.get("history", False)), axes, bool(run.get("verify", True)), rows,
                 bool(run.get("carriers", False)))


def load_grid(path, **kw) -> Sweep:
    """Read a grid TOML file (see the module docstring)."""
    path = Path(path)
    if not path.is_file():
        raise GridError(f"grid = {str(path)!r} does not exist")
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as e:
        raise GridError(f"grid = {str(path)!r} is not valid TOML: {e}") from None
    return parse_grid(data, path.parent, **kw)


def canonical_fields(case) -> dict:
    """The case's fields with numbers in their declared type (100 and 100.0 are the same shear rate)."""
    fields = _case_fields()
    return {k: (float(v) if fields[k].type in ("float", "float | None", float) and isinstance(v, int) and not isinstance(v, bool) else v)
            for k, v in case.as_dict().items()}


HASH_BASELINE = {
    "phi": 0.1, "shear_rate": 100.0, "plate_radius": 0.015, "gap": 0.0005, "particle_radius": 0.0001,
    "particle_density": 1000.0, "viscosity": 0.001, "flow_index": 1.0, "fluid_density": 1000.0,
    "youngs_modulus": 100000.0, "poisson_ratio": 0.33, "restitution": 0.9, "friction": 0.3, "wall_friction": None,
    "tangential": "history", "dem_dt": 0.0, "steps_per_contact": 50.0, "cfd_dt": 0.0004, "t_end": 0.5,
    "gravity": 9.81, "buoyancy": True, "drag": "di_felice", "void_fraction": "kernel", "kernel_width": 0.0,
    "void_fraction_min": 0.3, "force_update": "held", "viscous_stress": "eps_div_tau", "mesh": "M1", "seed": 0,
    "dem_threads": 1, "sector": 1, "lubrication": False, "lubrication_model": "squeeze",
    "lubrication_min_gap": 0.01, "lubrication_cutoff": 0.05, "momentum_set": "II",
    "viscous_force": "printed",
}
"""Each :class:`~primer.coupling.case.SuspensionCase` field's value that a case's name leaves out: the
field's default when it was added (for the fields up to ``tangential``, their defaults of 2026-12-24). Frozen:
a default that changes later must not change here, so that a case at the new default gets a new name
instead of the name (and the cached result) of a case run at the old one. A new field goes in with its
first default (a test checks every field is here)."""


def _hashed_fields(case) -> dict:
    """The canonical fields that differ from :data:`HASH_BASELINE`, and φ and γ̇_R always: a field added to
    SuspensionCase later, at its default, leaves every earlier case's name as it was, and a default changed
    later gives its cases new names."""
    missing = sorted(set(_case_fields()) - set(HASH_BASELINE))
    if missing:
        raise RuntimeError(f"SuspensionCase fields {missing} have no entry in primer.sweep.HASH_BASELINE: add each "
                           "with the default it was added with")
    return {k: v for k, v in canonical_fields(case).items()
            if k in GRID_AXES_REQUIRED or v != HASH_BASELINE[k]}


def case_hash(case) -> str:
    """Stable 16-hex-digit name of a case: SHA-256 of its (canonical) fields that are not at their values in
    :data:`HASH_BASELINE` (and φ, γ̇_R), as sorted, compact JSON."""
    text = json.dumps(_hashed_fields(case), sort_keys=True, separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def result_path(out: Path, case) -> Path:
    return Path(out) / f"{RESULT_PREFIX}{case_hash(case)}.json"


FAILURE_PREFIX = "failed-"


def failure_path(out: Path, case) -> Path:
    """Where the record of a case that failed is kept (its case and error; removed when it is run again and
    succeeds). A resumed sweep runs such a case again: the code may have been mended since."""
    return Path(out) / f"{FAILURE_PREFIX}{case_hash(case)}.json"


def write_atomic(path: Path, payload: dict) -> Path:
    """Write JSON to a temporary file in the same folder, then rename it into place (all or nothing)."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        tmp.write_text(json.dumps(payload, indent=2, ensure_ascii=False, allow_nan=False))
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()
    return path


def run_one(case_fields: dict, diffusion_times: float = 1.0, strain_units: float = 20.0, history: bool = False,
            verify: bool = True, out=None, carriers: bool = False) -> dict:
    """Run one case (in a worker); returns the JSON payload of its result file. With ``verify`` a steady
    verdict is tested as the lessons do (:func:`~primer.coupling.rheometer.run_to_steady_state`). A DEM run
    that stops leaves its checkpoint beside the case's failure record in the sweep's folder ``out``
    (``failed-{hash}-dem-step{N}.npz``; the working folder if this worker cannot see ``out``). With
    ``carriers`` (and particles) the result holds ``carriers``: :func:`~primer.coupling.budgets.carrier_split`
    over the summary's window, or ``{"not_booked": why}`` for a model the budgets do not book or a window too
    short for their batches."""
    from ._lesson import _jsonable
    from .coupling import budgets, rheometer

    case = rheometer.SuspensionCase(**case_fields)
    t0 = time.perf_counter()
    folder = out if out is not None and Path(out).is_dir() else "."
    sim = rheometer.CoupledRheometer(case)
    flux, why = None, None
    if carriers and sim.n:
        why = budgets.unbooked(sim)
        if why is None:
            # from the earliest start a steady window can have: half the rule's least time
            t_min = rheometer.steady_min_time(case, diffusion_times, strain_units)
            flux = budgets.AngularMomentumFlux(t_start=0.5 * t_min, every=CARRIER_EVERY)
    res, _, sim = rheometer.run_to_steady_state(case, None, (), diffusion_times=diffusion_times,
                                                strain_units=strain_units, verify=verify, failure_dir=folder,
                                                failure_name=failure_path(folder, case).stem + "-dem", sim=sim,
                                                trackers=(flux,) if flux is not None else ())
    if carriers and sim.n:
        if flux is not None:
            try:
                res["carriers"] = budgets.carrier_split(flux, 0.5 * res["t_end"], res["t_end"])
            except ValueError as e:
                why = str(e)
        if why is not None:
            res["carriers"] = {"not_booked": why}
    payload = {"hash": case_hash(case), "case": case.as_dict(), "result": _jsonable(res),
               "host": socket.gethostname(), "pid": os.getpid(), "seconds": time.perf_counter() - t0,
               "finished": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())}
    if history:
        payload["torque_history"] = _jsonable(sim.torque_history())
    return payload


class _Serial:
    """An executor that runs in this process (``workers = 0``), with the futures interface we use.

    A future runs its case when its result is asked for, so each case is written before the next starts."""

    class _Lazy:
        def __init__(self, fn, args):
            self._fn, self._args, self._done, self._value = fn, args, False, None

        def result(self):
            if not self._done:
                self._done = True
                self._value = self._fn(*self._args)
            return self._value

    def submit(self, fn, *args):
        return self._Lazy(fn, args)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False


def _executor(sweep: Sweep, client=None):
    """(submit(fn, *args) -> future, as_completed(futures), context manager)."""
    if client is not None or sweep.scheduler:
        from dask.distributed import Client, as_completed

        own = client is None
        client = Client(sweep.scheduler) if own else client

        class _Ctx:
            def __enter__(self):
                return self

            def __exit__(self, *exc):
                if own:
                    client.close()
                return False

        def submit(fn, *args):
            return client.submit(fn, *args, pure=False, key=f"primer-case-{case_hash_from_fields(args[0])}")

        return submit, as_completed, _Ctx()
    if sweep.workers == 0:
        ex = _Serial()
        return ex.submit, lambda fs: list(fs), ex
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, as_completed

    # spawn, not fork: a parent that has run OpenMP threads (primer._threads) cannot fork safely
    ex = ProcessPoolExecutor(max_workers=sweep.workers, mp_context=multiprocessing.get_context("spawn"))
    return ex.submit, as_completed, ex


def case_hash_from_fields(fields: dict) -> str:
    from .coupling.rheometer import SuspensionCase
    return case_hash(SuspensionCase(**fields))


def run_sweep(sweep: Sweep, *, client=None, log=print) -> list[dict]:
    """Run every case of ``sweep`` that has no result file yet; returns one status row per case.

    client: an existing ``dask.distributed.Client`` to use (else ``sweep.scheduler`` or local processes).
    """
    out = Path(sweep.out)
    out.mkdir(parents=True, exist_ok=True)
    rows, todo = {}, []
    for case in sweep.cases:
        h = case_hash(case)
        row = {"hash": h, "phi": case.phi, "shear_rate": case.shear_rate, "seed": case.seed,
               "file": str(result_path(out, case).name)}
        if result_path(out, case).exists():
            row["status"] = "skipped"
        else:
            todo.append(case)
        rows[h] = row
    log(f"primer sweep: {len(sweep.cases)} cases, {len(sweep.cases) - len(todo)} already done, "
        f"{len(todo)} to run → {out}")
    t0 = time.perf_counter()
    if todo:
        submit, as_completed, ctx = _executor(sweep, client)
        with ctx:
            futures = {}
            for case in todo:
                futures[submit(run_one, case.as_dict(), sweep.diffusion_times, sweep.strain_units, sweep.history,
                               sweep.verify, str(out.resolve()), sweep.carriers)] = case
            for i, fut in enumerate(as_completed(list(futures)), 1):
                case = futures[fut]
                row = rows[case_hash(case)]
                try:
                    payload = fut.result()
                except Exception as e:   # noqa: BLE001 - one failed case must not stop the sweep
                    row.update(status="failed", error=f"{type(e).__name__}: {e}")
                    write_atomic(failure_path(out, case), {"case": canonical_fields(case), "error": row["error"]})
                    log(f"  [{i}/{len(todo)}] φ = {case.phi:g}, γ̇ = {case.shear_rate:g}, seed {case.seed}: "
                        f"FAILED ({row['error']})")
                    continue
                write_atomic(result_path(out, case), payload)
                failure_path(out, case).unlink(missing_ok=True)
                T = payload["result"].get("total_torque")
                row.update(status="done", total_torque=T, seconds=payload["seconds"])
                log(f"  [{i}/{len(todo)}] φ = {case.phi:g}, γ̇ = {case.shear_rate:g}, seed {case.seed}: "
                    f"T = {T:.4e} N m ({payload['seconds']:.1f} s)")
    ordered = [rows[case_hash(c)] for c in sweep.cases]
    for row in ordered:
        if row["status"] == "skipped" and "total_torque" not in row:
            try:
                row["total_torque"] = json.loads((out / row["file"]).read_text())["result"].get("total_torque")
            except (OSError, ValueError, KeyError):
                row["total_torque"] = None
    write_atomic(out / "summary.json", {"cases": ordered, "axes": sweep.axes,
                                        "seconds": time.perf_counter() - t0})
    return ordered


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="primer sweep", description="Run a resumable grid of coupled rheometer cases "
                                "(φ × γ̇_R × seed × model options) from a TOML file.")
    p.add_argument("grid", type=Path, help="the grid TOML file")
    p.add_argument("--out", type=Path, default=None, help="results folder (default: [run] out of the grid file)")
    p.add_argument("--workers", type=int, default=None, help="local worker processes (0: in this process)")
    p.add_argument("--scheduler", default=None, help="address of a Dask scheduler, e.g. tcp://127.0.0.1:8786")
    p.add_argument("--quick", action="store_true", help="cap t_end at 0.01 s and use mesh M1 for every case")
    p.add_argument("--seed", type=int, default=None, help="run only this packing seed (replaces the grid's seed list)")
    p.add_argument("--dry-run", action="store_true", help="list the cases and their result files, run nothing")
    args = p.parse_args(argv)
    # one core per case (the sweep is the parallelism): SuspensionCase.dem_threads = 1 already keeps the
    # DEM serial. NUMBA_NUM_THREADS is not touched here: changing it in a running process breaks numba's
    # next compilation ("Cannot set NUMBA_NUM_THREADS to a different value once the threads have been launched").
    try:
        sweep = load_grid(args.grid, quick=args.quick, seed=args.seed)
    except GridError as e:
        p.error(str(e))
    if args.out is not None:
        sweep.out = args.out
    if args.workers is not None:
        if args.workers < 0:
            p.error(f"--workers = {args.workers} is not allowed: it must be ≥ 0")
        sweep.workers = args.workers
    if args.scheduler:
        sweep.scheduler = args.scheduler
    if args.dry_run:
        for c in sweep.cases:
            done = "done" if result_path(sweep.out, c).exists() else "todo"
            print(f"{result_path(sweep.out, c)}  {done}  φ = {c.phi:g}, γ̇ = {c.shear_rate:g}, seed {c.seed}")
        return 0
    rows = run_sweep(sweep)
    failed = [r for r in rows if r["status"] == "failed"]
    print(f"done: {sum(r['status'] == 'done' for r in rows)}, skipped: {sum(r['status'] == 'skipped' for r in rows)}, "
          f"failed: {len(failed)}; summary in {Path(sweep.out) / 'summary.json'}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
