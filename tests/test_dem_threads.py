"""Results independent of the thread count: the pair pass runs in chunks of rows fixed by the particle
count (or ``pair_chunks``), each adding into its own window of the accumulator, and the gather sums each
particle's chunk rows in chunk order (primer.dem.neighbours.chunk_windows, primer.dem.forces,
primer.dem.integrate). So a run is the same bit for bit on 1, 2, 3 or 4 threads — more threads than this
machine may have cores (numba allows it). One child process with NUMBA_NUM_THREADS = 4 runs every case at each thread count (the parent's
numba may have fewer threads); a race, or a sum whose order follows the thread split, shows as a
difference in the last bits within a few steps and grows from there."""
import json
import os
import subprocess
import sys

import numpy as np

CHILD = r"""
import json, sys
import numba
import numpy as np
from primer.dem import Material, Simulation, State, pack_gap, pack_slab, periodic_slab, rheometer_sector

R = 100e-6
MAT = Material(youngs_modulus=5e6, poisson_ratio=0.33, restitution=0.7, friction=0.4, density=1000.0,
               rolling_friction=0.05)


def slab():
    # a dense sheared slab between walls with the epsd2 rolling spring: pairs, walls, rolling moments
    pk = pack_slab(0.45, 1.5e-3, 1.5e-3, 0.5e-3, R, seed=2, method="growth")
    rng = np.random.default_rng(2)
    st = State.from_positions(pk.pos, R, MAT.density, vel=rng.normal(0, 0.05, pk.pos.shape))
    return Simulation(MAT, st, periodic_slab(1.5e-3, 1.5e-3, 0.5e-3, 0.3), dt=0.1 * MAT.rayleigh_time(R),
                      min_parallel_n=0, rolling="epsd2", pair_chunks=7)


def sector():
    # a quarter sector of the rheometer gap with swirl, gravity and cdt rolling: images across the cut
    pk = pack_gap(0.45, 2.0e-3, 0.5e-3, R, seed=3, sector=4, method="growth")
    n = len(pk.pos)
    rng = np.random.default_rng(3)
    vel = np.column_stack([-100.0 * pk.pos[:, 1], 100.0 * pk.pos[:, 0], np.zeros(n)]) + rng.normal(0, 0.05, (n, 3))
    st = State.from_positions(pk.pos, R, 1000.0, vel=vel, omg=rng.normal(0, 200, (n, 3)))
    return Simulation(MAT, st, rheometer_sector(2.0e-3, 0.5e-3, 200.0, 4), dt=0.1 * MAT.rayleigh_time(R),
                      gravity=(0, 0, -9.81), min_parallel_n=0, pair_chunks=5)


out = {}
for th in (1, 2, 3, 4):
    numba.set_num_threads(th)
    for name, make in (("slab", slab), ("sector", sector)):
        sim = make()
        sim.step(300)
        s = sim.state
        across = int(((s.pair_flag == 1) & (s.nb_m != 0)).sum()) if s.nb_m.size else 0
        out[f"{name}/{th}"] = dict(rebuilds=sim.rebuilds, contacts=int((s.pair_flag == 1).sum()), across=across,
                                   arrays=[a.tobytes().hex() for a in (s.pos, s.vel, s.omg, s.force, s.torque,
                                                                       s.pair_hist, s.wall_hist)])
json.dump(out, sys.stdout)
"""


def test_one_to_four_threads_bit_identical():
    env = dict(os.environ, NUMBA_NUM_THREADS="4")
    run = subprocess.run([sys.executable, "-c", CHILD], env=env, capture_output=True, text=True, timeout=900)
    assert run.returncode == 0, run.stderr[-3000:]
    out = json.loads(run.stdout)
    for name in ("slab", "sector"):
        ref = out[f"{name}/1"]
        assert ref["rebuilds"] >= 2 and ref["contacts"] > 50, (name, ref)
        assert name == "slab" or ref["across"] > 0, ref        # contacts with an image across the cut
        for th in (2, 3, 4):
            got = out[f"{name}/{th}"]
            same = [a == b for a, b in zip(ref["arrays"], got["arrays"])]
            assert all(same), (name, th, same)


def test_chunk_windows_are_disjoint_and_hold_every_slot():
    """The windows of the chunks never overlap (so no two threads write one row), each holds both
    members of every slot of its chunk, and a particle's mask has exactly the chunks that add to it."""
    from primer.dem import pack_slab
    from primer.dem.neighbours import build_verlet_list, cell_grid, chunk_windows, spatial_order

    R = 100e-6
    pk = pack_slab(0.3, 3e-3, 3e-3, 0.5e-3, R, seed=4)
    lo3, length = np.zeros(3), np.array([3e-3, 3e-3, 0.5e-3])
    per = np.array([1, 1, 0])
    ncell, cell = cell_grid(lo3, length, 2.3 * R, per)
    pos = pk.pos[spatial_order(pk.pos, lo3, cell, ncell, per)]
    rad = np.full(len(pos), R)
    start, nbj = build_verlet_list(pos, rad, 0.3 * R, lo3, cell, ncell, per, length)
    n = len(pos)
    assert len(nbj) > n          # a list with pairs across chunks to check
    for nchunk in (1, 2, 5, 64):
        lo, offset, mask = chunk_windows(start, nbj, nchunk)
        owner = -np.ones(offset[-1], int)
        want = np.zeros(n, np.uint64)
        for c in range(nchunk):
            r0, r1 = c * n // nchunk, (c + 1) * n // nchunk
            assert lo[c] == r0
            members = set()
            for i in range(r0, r1):
                for j in nbj[start[i]:start[i + 1]]:
                    members |= {i, int(j)}
            for k in members:
                row = offset[c] + k - lo[c]
                assert offset[c] <= row < offset[c + 1]
                assert owner[row] in (-1, c)
                owner[row] = c
                want[k] |= np.uint64(1) << np.uint64(c)
        assert np.array_equal(mask, want)
