r"""``primer export``: the rheometer case as an OpenFOAM case and as a LIGGGHTS input script.

So that a user can rerun the primer case in the production codes:

    primer export --out DIR [--mesh M1] [--phi 0.1] [--shear-rate 100] [--power-law K N] [--rim slip]

writes

* ``DIR/openfoam/`` — an incompressible ``pimpleFoam`` case (OpenFOAM.com v2xxx, or OpenFOAM.org
  up to v9, which read ``constant/transportProperties``):

  - ``system/blockMeshDict``: an O-grid of the cylinder of radius R and height H — a square core block
    and four outer blocks whose outer edges are circular arcs. The paper's meshes M1–M3 are
    R × θ × H = 15×30×4, 30×60×8, 60×120×16 cells. Each outer block spans a quarter of the
    circumference, so θ is rounded up to a multiple of 4 (M1: 32 instead of 30; M2 and M3 exact);
    the core has nθ/4 × nθ/4 cells and along a radius there are round(nθ/8) core cells plus
    n_R − round(nθ/8) outer cells. The core half-width a = R (nθ/4)/(nθ/4 + 2 n_out) makes the cells
    of the core and of the outer blocks the same size on the x and y axes. Patches: ``top`` (z = H),
    ``bottom`` (z = 0), ``rim`` (r = R).
  - ``system/controlDict`` with a ``forces`` function object on ``top`` (CofR (0 0 0), ρ_inf = ρ):
    the torque on the plate about the z axis is the z component of its moment.
  - ``system/fvSchemes``, ``system/fvSolution`` (PIMPLE; the pressure level is fixed by pRefCell,
    since every boundary is closed).
  - ``constant/transportProperties``: Newtonian (ν = η/ρ) or OpenFOAM's ``powerLaw`` (kinematic
    k/ρ, n, with nuMin/nuMax at γ̇ = 10⁶ and γ̇_ε = 10⁻⁵ s⁻¹, primer's regularisation);
    ``constant/momentumTransport`` and ``constant/turbulenceProperties`` (laminar).
  - ``0/U``: ``top`` ``rotatingWallVelocity`` (origin (0 0 0), axis (0 0 1), omega Ω = γ̇_R H/R),
    ``bottom`` ``noSlip``, ``rim`` ``slip`` (default) or ``noSlip`` (``--rim wall``). **The rim:**
    primer's analytic case has a traction-free rim (τ_rθ = 0, natural in the weak form). OpenFOAM's
    ``slip`` is not traction free: it zeroes the normal velocity and the normal gradient of the
    tangential velocity, i.e. ∂v_θ/∂r = 0, which is primer's ``rim="slip"`` of
    :mod:`primer.fem.swirl` (τ_rθ = −η v/R on the rim). Compare OpenFOAM's torque with
    ``solve_swirl(..., rim="slip")`` (or ``rim="wall"`` for ``--rim wall``), not with Eq 8.
  - ``0/p`` (kinematic pressure, zeroGradient everywhere).

* ``DIR/liggghts/in.rheometer`` and ``DIR/liggghts/meshes/top.stl`` — the DEM half of the case in
  LIGGGHTS-PUBLIC 3.x: ``atom_style granular``, the material as ``fix property/global``
  (youngsModulus, poissonsRatio, coefficientRestitution, coefficientFriction), ``pair_style gran
  model hertz tangential history``, the bottom plate and the rim as primitive ``wall/gran`` walls,
  the top plate as an STL disc (``fix mesh/surface/stress``, whose global vector component 6 is the
  torque about z from the particles) rotated at Ω by ``fix move/mesh ... rotate``, gravity, and
  particles inserted by ``fix insert/pack`` with ``volumefraction_region`` such that the *gap*
  holds primer's φ (the insertion region stays r_p + skin/2 clear of the top mesh, as LIGGGHTS
  requires, so its own volume fraction is higher). There is no fluid in this script: the coupling
  to OpenFOAM is CFDEMcoupling's job. Random insertion by ``insert/pack`` reaches region fractions
  of about 0.35–0.4; above that (φ ≳ 0.2 here) LIGGGHTS inserts fewer particles and says so. With
  ``--packing primer`` the script reads primer's own packing instead (``packing.data``, written by
  :func:`primer.dem.pack_gap` with the case's seed, with the Eq 6 start velocities of primer's
  coupled driver): the same particles at any φ.

Also ``DIR/case.json`` (the SuspensionCase) and ``DIR/README.md`` (how to run both).

Checked with OpenFOAM v1912 and LIGGGHTS-PUBLIC 3.8.0 (Debian packages ``openfoam``, ``liggghts``):
blockMesh/checkMesh accept M1–M3; pimpleFoam's steady torque (t = 0.4 s, slip rim) is 1.34 % below Eq 8
on M1 and 0.20 % below on M2. Most of it is geometry: blockMesh's faces are flat, so the rim is a
polygon whose polar moment ∫r² dA is 1.28 % (32 sides) and 0.36 % (60 sides) below the disc's. LIGGGHTS
runs the script with both packings.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from .fem.mesh import PAPER_MESHES
from .geometry import ParallelPlate

#: the paper's O-grid counts R × θ × H (§3.1)
OGRID_MESHES = {"M1": (15, 30, 4), "M2": (30, 60, 8), "M3": (60, 120, 16)}
RIMS = {"slip": "slip", "wall": "noSlip"}
PACKINGS = ("insert", "primer")

_HEADER = r"""/*--------------------------------*- C++ -*----------------------------------*\
  primer export: {what}
  {note}
\*---------------------------------------------------------------------------*/
FoamFile
{{
    version     2.0;
    format      ascii;
    class       {cls};
{location}    object      {obj};
}}
// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

"""


def _f(x: float) -> str:
    """A number for a dictionary: 15 significant digits (no round-off noise such as 0.0153999…)."""
    x = float(x)
    return "0" if x == 0 else format(x, ".15g")


def _foam(cls: str, obj: str, body: str, what: str, location: str | None = None, note: str = "") -> str:
    loc = f'    location    "{location}";\n' if location else ""
    return _HEADER.format(what=what, note=note or "written by `primer export`; see primer/export.py",
                          cls=cls, obj=obj, location=loc) + body.strip("\n") + "\n\n// ************************************************************************* //\n"


# --- blockMesh O-grid ------------------------------------------------------------------------------

def ogrid_counts(mesh: str) -> dict:
    """Cell counts of the O-grid for mesh "M1"–"M3": core (nq × nq), outer radial n_out, vertical nz."""
    if mesh not in OGRID_MESHES:
        raise ValueError(f"mesh = {mesh!r} is not allowed: use one of {sorted(OGRID_MESHES)}")
    n_r, n_theta, n_z = OGRID_MESHES[mesh]
    nq = -(-n_theta // 4)                      # cells along each quarter of the circumference
    core_half = round(nq / 2)
    n_out = n_r - core_half
    return {"nq": nq, "n_out": n_out, "nz": n_z, "n_theta": 4 * nq, "n_r": n_r,
            "cells": (nq * nq + 4 * nq * n_out) * n_z}


def ogrid_vertices(radius: float, gap: float, mesh: str):
    """The 16 vertices (x, y, z) [m] of the O-grid and the core half-width a [m]."""
    c = ogrid_counts(mesh)
    a = radius * c["nq"] / (c["nq"] + 2 * c["n_out"])
    rc = radius / math.sqrt(2.0)
    ring = [(-a, -a), (a, -a), (a, a), (-a, a), (-rc, -rc), (rc, -rc), (rc, rc), (-rc, rc)]
    return [(x, y, z) for z in (0.0, gap) for (x, y) in ring], a


def blockmesh_dict(plate: ParallelPlate, mesh: str = "M1") -> str:
    """``system/blockMeshDict`` of the cylinder R × H as an O-grid (see the module docstring)."""
    c = ogrid_counts(mesh)
    R, H = plate.radius, plate.gap
    verts, a = ogrid_vertices(R, H, mesh)
    nq, no, nz = c["nq"], c["n_out"], c["nz"]
    vtext = "\n".join(f"    ({_f(x)} {_f(y)} {_f(z)})  // {i}" for i, (x, y, z) in enumerate(verts))
    # hexes: bottom four counter-clockwise seen from +z, then the same four at z = H (+8)
    quads = {"core": ((0, 1, 2, 3), (nq, nq)), "south": ((4, 5, 1, 0), (nq, no)), "east": ((5, 6, 2, 1), (nq, no)),
             "north": ((6, 7, 3, 2), (nq, no)), "west": ((7, 4, 0, 3), (nq, no))}
    blocks = "\n".join(f"    hex ({' '.join(map(str, q))} {' '.join(str(v + 8) for v in q)}) ({n1} {n2} {nz}) "
                       f"simpleGrading (1 1 1)  // {name}" for name, (q, (n1, n2)) in quads.items())
    arcs = []
    for z, off in ((0.0, 0), (H, 8)):
        for (i, j), (x, y) in (((4, 5), (0, -R)), ((5, 6), (R, 0)), ((6, 7), (0, R)), ((7, 4), (-R, 0))):
            arcs.append(f"    arc {i + off} {j + off} ({_f(x)} {_f(y)} {_f(z)})")
    top = [(8, 9, 10, 11), (12, 13, 9, 8), (13, 14, 10, 9), (14, 15, 11, 10), (15, 12, 8, 11)]
    bottom = [(0, 3, 2, 1), (4, 0, 1, 5), (5, 1, 2, 6), (6, 2, 3, 7), (7, 3, 0, 4)]
    rim = [(4, 5, 13, 12), (5, 6, 14, 13), (6, 7, 15, 14), (7, 4, 12, 15)]

    def faces(fs):
        return "\n".join(f"            ({' '.join(map(str, f))})" for f in fs)

    body = f"""
// O-grid of the rheometer gap: radius R = {_f(R)} m, height H = {_f(H)} m, mesh {mesh}
// (paper R x theta x H = {'x'.join(map(str, OGRID_MESHES[mesh]))}; here theta = {c['n_theta']}, {c['cells']} cells)
// core half-width a = {_f(a)} m; core {nq} x {nq}, outer blocks {nq} (theta) x {no} (radial), {nz} layers

convertToMeters 1;

vertices
(
{vtext}
);

blocks
(
{blocks}
);

edges
(
{chr(10).join(arcs)}
);

boundary
(
    top
    {{
        type wall;
        faces
        (
{faces(top)}
        );
    }}
    bottom
    {{
        type wall;
        faces
        (
{faces(bottom)}
        );
    }}
    rim
    {{
        type wall;
        faces
        (
{faces(rim)}
        );
    }}
);

mergePatchPairs
(
);
"""
    return _foam("dictionary", "blockMeshDict", body, "blockMesh O-grid", "system")


# --- the other dictionaries ----------------------------------------------------------------------

def control_dict(case, write_interval: int = 50) -> str:
    end = case.t_end
    return _foam("dictionary", "controlDict", f"""
application     pimpleFoam;

startFrom       startTime;
startTime       0;
stopAt          endTime;
endTime         {_f(end)};
deltaT          {_f(case.cfd_dt)};

writeControl    timeStep;
writeInterval   {write_interval};
purgeWrite      0;
writeFormat     ascii;
writePrecision  10;
writeCompression off;
timeFormat      general;
timePrecision   8;
runTimeModifiable true;

functions
{{
    // torque on the rotating plate: the z component of the moment about CofR (0 0 0) (axis z);
    // the pressure is kinematic (p/rho), so forces needs rho rhoInf with the fluid density
    plateTorque
    {{
        type            forces;
        libs            ("libforces.so");
        writeControl    timeStep;
        writeInterval   1;
        log             true;
        patches         (top);
        rho             rhoInf;
        rhoInf          {_f(case.fluid_density)};
        CofR            (0 0 0);
    }}
}}
""", "controlDict", "system")


def fv_schemes() -> str:
    return _foam("dictionary", "fvSchemes", """
ddtSchemes
{
    default         Euler;
}

gradSchemes
{
    default         Gauss linear;
}

divSchemes
{
    default         Gauss linear;
    div(phi,U)      Gauss linear;
}

laplacianSchemes
{
    default         Gauss linear corrected;
}

interpolationSchemes
{
    default         linear;
}

snGradSchemes
{
    default         corrected;
}
""", "fvSchemes", "system")


def fv_solution() -> str:
    return _foam("dictionary", "fvSolution", """
solvers
{
    p
    {
        solver          GAMG;
        smoother        GaussSeidel;
        tolerance       1e-08;
        relTol          0.01;
    }

    pFinal
    {
        $p;
        relTol          0;
    }

    "(U|UFinal)"
    {
        solver          smoothSolver;
        smoother        symGaussSeidel;
        tolerance       1e-10;
        relTol          0;
    }
}

PIMPLE
{
    momentumPredictor          yes;
    nOuterCorrectors           1;
    nCorrectors                2;
    nNonOrthogonalCorrectors   1;
    pRefCell                   0;
    pRefValue                  0;
}
""", "fvSolution", "system")


def transport_properties(case, law=None) -> str:
    """Newtonian ν = η/ρ, or OpenFOAM's kinematic ``powerLaw`` for a :class:`primer.rheology.PowerLaw`."""
    rho = case.fluid_density
    if law is None:
        body = f"""
// Newtonian: eta = {_f(case.viscosity)} Pa s, rho = {_f(rho)} kg/m^3
transportModel  Newtonian;

nu              [0 2 -1 0 0 0 0] {_f(case.viscosity / rho)};
"""
    else:
        from .rheology import PowerLaw

        if not isinstance(law, PowerLaw):
            raise ValueError(f"law = {law!r} is not allowed: export writes Newtonian (law=None) or a PowerLaw")
        k = law.k / rho
        floor = law.rate_floor if law.rate_floor > 0 else 1e-5
        nu_at = lambda g: k * g ** (law.n - 1.0)
        lo, hi = sorted((nu_at(1e6), nu_at(floor)))
        body = f"""
// power law eta = k gamma_dot^(n-1): k = {_f(law.k)} Pa s^n, n = {_f(law.n)}, rho = {_f(rho)} kg/m^3;
// OpenFOAM's powerLaw is kinematic (k/rho) and bounded by nuMin/nuMax, taken at gamma_dot = 1e6 1/s and
// at primer's regularisation gamma_dot_eps = {_f(floor)} 1/s
transportModel  powerLaw;

powerLawCoeffs
{{
    k               [0 2 -1 0 0 0 0] {_f(k)};
    n               [0 0 0 0 0 0 0] {_f(law.n)};
    nuMin           [0 2 -1 0 0 0 0] {_f(lo)};
    nuMax           [0 2 -1 0 0 0 0] {_f(hi)};
}}
"""
    return _foam("dictionary", "transportProperties", body, "viscosity model", "constant")


def laminar(obj: str) -> str:
    return _foam("dictionary", obj, "\nsimulationType  laminar;\n", "laminar flow", "constant")


def velocity_field(case, rim: str = "slip") -> str:
    if rim not in RIMS:
        raise ValueError(f"rim = {rim!r} is not allowed: use one of {sorted(RIMS)}")
    plate = ParallelPlate(case.plate_radius, case.gap)
    omega = plate.angular_velocity(case.shear_rate)
    note = ("slip: zero normal velocity and zero normal gradient of the tangential velocity (dv/dr = 0), "
            "primer's rim='slip' - NOT traction free" if rim == "slip" else "noSlip: a stationary cylinder, primer's rim='wall'")
    return _foam("volVectorField", "U", f"""
// rim shear rate {_f(case.shear_rate)} 1/s: Omega = gamma_R H / R = {_f(omega)} rad/s
dimensions      [0 1 -1 0 0 0 0];

internalField   uniform (0 0 0);

boundaryField
{{
    top
    {{
        type            rotatingWallVelocity;
        origin          (0 0 0);
        axis            (0 0 1);
        omega           {_f(omega)};
        value           uniform (0 0 0);
    }}
    bottom
    {{
        type            noSlip;
    }}
    rim
    {{
        // {note}
        type            {RIMS[rim]};
    }}
}}
""", "velocity", "0")


def pressure_field() -> str:
    return _foam("volScalarField", "p", """
dimensions      [0 2 -2 0 0 0 0];

internalField   uniform 0;

boundaryField
{
    top
    {
        type            zeroGradient;
    }
    bottom
    {
        type            zeroGradient;
    }
    rim
    {
        type            zeroGradient;
    }
}
""", "kinematic pressure", "0")


def write_openfoam(case, out, mesh: str = "M1", law=None, rim: str = "slip") -> list[Path]:
    """Write the OpenFOAM case into ``out``; returns the files written."""
    out = Path(out)
    plate = ParallelPlate(case.plate_radius, case.gap)
    files = {
        "system/blockMeshDict": blockmesh_dict(plate, mesh),
        "system/controlDict": control_dict(case),
        "system/fvSchemes": fv_schemes(),
        "system/fvSolution": fv_solution(),
        "constant/transportProperties": transport_properties(case, law),
        "constant/momentumTransport": laminar("momentumTransport"),
        "constant/turbulenceProperties": laminar("turbulenceProperties"),
        "0/U": velocity_field(case, rim),
        "0/p": pressure_field(),
    }
    written = []
    for rel, text in files.items():
        p = out / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(text)
        written.append(p)
    return written


# --- LIGGGHTS ------------------------------------------------------------------------------------

def _is_prime(n: int) -> bool:
    if n < 2:
        return False
    i = 2
    while i * i <= n:
        if n % i == 0:
            return False
        i += 1
    return True


def liggghts_seed(seed: int, k: int = 0) -> int:
    """A prime > 10000 (LIGGGHTS wants prime seeds) determined by primer's seed and a stream index k."""
    n = 10007 + 1000 * (3 * int(seed) + k)
    while not _is_prime(n):
        n += 1
    return n


def disc_stl(radius: float, z: float, segments: int = 72, name: str = "top") -> str:
    """ASCII STL of a flat disc at height z [m], a fan of triangles whose polygon circumscribes radius R."""
    rp = radius / math.cos(math.pi / segments)
    lines = [f"solid {name}"]
    for k in range(segments):
        a0, a1 = 2 * math.pi * k / segments, 2 * math.pi * (k + 1) / segments
        pts = [(0.0, 0.0), (rp * math.cos(a0), rp * math.sin(a0)), (rp * math.cos(a1), rp * math.sin(a1))]
        lines.append("  facet normal 0 0 -1")     # facing the particles below
        lines.append("    outer loop")
        for x, y in (pts[0], pts[2], pts[1]):     # clockwise seen from +z: normal -z
            lines.append(f"      vertex {x:.9e} {y:.9e} {z:.9e}")
        lines.append("    endloop")
        lines.append("  endfacet")
    lines.append(f"endsolid {name}")
    return "\n".join(lines) + "\n"


def insertion_region(case, skin: float):
    """(region radius, z_lo, z_hi) [m] of the insert/pack cylinder and its volume fraction target [-]."""
    rp = case.particle_radius
    r_ins = case.plate_radius - rp
    z_lo, z_hi = rp, case.gap - rp - 0.5 * skin          # LIGGGHTS: keep r_p + skin/2 from the mesh wall
    v_gap = math.pi * case.plate_radius**2 * case.gap
    v_region = math.pi * r_ins**2 * (z_hi - z_lo)
    return r_ins, z_lo, z_hi, case.phi * v_gap / v_region


def packing_data(case, packing) -> str:
    """A LIGGGHTS ``read_data`` file of primer's packing: atom-ID type diameter density x y z, and the
    start velocities of primer's coupled driver (Eq 6, v_θ = rΩz/H; no spin) in the Velocities section."""
    R, H, rp = case.plate_radius, case.gap, case.particle_radius
    margin = 4 * rp
    omega = ParallelPlate(R, H).angular_velocity(case.shear_rate)
    lines = ["LIGGGHTS data file written by primer export (primer.dem.pack_gap)", "",
             f"{len(packing.pos)} atoms", "1 atom types", "",
             f"{_f(-R - margin)} {_f(R + margin)} xlo xhi", f"{_f(-R - margin)} {_f(R + margin)} ylo yhi",
             f"{_f(-margin)} {_f(H + margin)} zlo zhi", "", "Atoms", ""]
    for i, (x, y, z) in enumerate(packing.pos, 1):
        lines.append(f"{i} 1 {2 * rp:.10g} {case.particle_density:.10g} {x:.17g} {y:.17g} {z:.17g}")
    lines += ["", "Velocities", ""]
    for i, (x, y, z) in enumerate(packing.pos, 1):
        vt = omega * z / H                     # v_θ / r
        lines.append(f"{i} {-vt * y:.17g} {vt * x:.17g} 0 0 0 0")
    return "\n".join(lines) + "\n"


def liggghts_input(case, packing: str = "insert") -> str:
    """The LIGGGHTS-PUBLIC 3.x input script of the case (see the module docstring).

    packing: "insert" — LIGGGHTS inserts the particles itself (``fix insert/pack``); "primer" — the
    script reads primer's packing (``read_data packing.data``, see :func:`packing_data`), the same
    particles, positions and start velocities as primer's coupled run of this case and seed.
    """
    if packing not in PACKINGS:
        raise ValueError(f"packing = {packing!r} is not allowed: use one of {PACKINGS}")
    R, H, rp = case.plate_radius, case.gap, case.particle_radius
    d = 2 * rp
    skin = 0.2 * d
    plate = ParallelPlate(R, H)
    omega = plate.angular_velocity(case.shear_rate)
    period = 2 * math.pi / omega if omega != 0 else 0.0
    margin = 2 * d
    steps = int(round(case.t_end / case.dem_time_step))
    r_ins, z_lo, z_hi, phi_region = insertion_region(case, skin)
    n_target = int(round(case.phi * math.pi * R**2 * H / (4.0 / 3.0 * math.pi * rp**3)))
    lines = [
        "# primer export: the parallel-plate rheometer, DEM part (LIGGGHTS-PUBLIC 3.x), SI units",
        f"# R = {_f(R)} m, H = {_f(H)} m, gamma_R = {_f(case.shear_rate)} 1/s -> Omega = {_f(omega)} rad/s",
        f"# phi = {_f(case.phi)} in the gap (about {n_target} particles of radius {_f(rp)} m, as primer packs them)",
        "# no fluid here: the fluid coupling is CFDEMcoupling's job; torque of the particles on the top plate:",
        "# f_top[6] (about z, reference point (0 0 0)); the motor supplies minus that",
        "",
        "atom_style      granular",
        "atom_modify     map array",
        "boundary        f f f",
        "newton          off",
        "communicate     single vel yes",
        "units           si",
        "",
        *([f"region          domain block {_f(-R - margin)} {_f(R + margin)} {_f(-R - margin)} {_f(R + margin)} "
           f"{_f(-margin)} {_f(H + margin)} units box",
           "create_box      1 domain"] if packing == "insert" else
          ["# primer's packing (primer.dem.pack_gap, same seed): positions and Eq 6 start velocities",
           "read_data       packing.data"]),
        "",
        *(["# primer's scaled stiffness is below LIGGGHTS' SI sanity bound of 5e6 Pa: allow it explicitly",
            "soft_particles  yes"] if case.youngs_modulus < 5e6 else []),
        *(["hard_particles  yes"] if case.youngs_modulus > 1e9 else []),
        "",
        f"neighbor        {_f(skin)} bin",
        "neigh_modify    delay 0",
        "",
        "# material (walls: the same atom type 1, as in primer)",
        f"fix             m1 all property/global youngsModulus peratomtype {_f(case.youngs_modulus)}",
        f"fix             m2 all property/global poissonsRatio peratomtype {_f(case.poisson_ratio)}",
        f"fix             m3 all property/global coefficientRestitution peratomtypepair 1 {_f(case.restitution)}",
        f"fix             m4 all property/global coefficientFriction peratomtypepair 1 {_f(case.friction)}",
        "",
        "pair_style      gran model hertz tangential history",
        "pair_coeff      * *",
        "",
        f"timestep        {_f(case.dem_time_step)}",
        f"fix             gravi all gravity {_f(case.gravity)} vector 0.0 0.0 -1.0",
        "",
        "# walls: fixed bottom plate z = 0, rim cylinder r = R, rotating top plate z = H (an STL disc)",
        "fix             bottom all wall/gran model hertz tangential history primitive type 1 zplane 0.0",
        f"fix             rim all wall/gran model hertz tangential history primitive type 1 zcylinder {_f(R)} 0.0 0.0",
        "fix             top all mesh/surface/stress file meshes/top.stl type 1 reference_point 0.0 0.0 0.0",
        "fix             topwall all wall/gran model hertz tangential history mesh n_meshes 1 meshes top",
        f"fix             spin all move/mesh mesh top rotate origin 0.0 0.0 0.0 axis 0.0 0.0 1.0 period {_f(period)}",
        "",
        *(["# particles: region volume fraction chosen so that the whole gap holds phi",
            f"region          gap cylinder z 0.0 0.0 {_f(r_ins)} {_f(z_lo)} {_f(z_hi)} units box",
            f"fix             pts all particletemplate/sphere {liggghts_seed(case.seed, 0)} atom_type 1 density constant "
            f"{_f(case.particle_density)} radius constant {_f(rp)}",
            f"fix             pdd all particledistribution/discrete {liggghts_seed(case.seed, 1)} 1 pts 1.0",
            f"fix             ins all insert/pack seed {liggghts_seed(case.seed, 2)} distributiontemplate pdd "
            f"insert_every once overlapcheck yes volumefraction_region {_f(phi_region)} region gap ntry_mc 100000"]
          if packing == "insert" else []),
        "",
        "fix             integr all nve/sphere",
        "fix             ctg all check/timestep/gran 1000 0.2 0.2",
        "compute         rke all erotate/sphere",
        "thermo_style    custom step atoms ke c_rke f_top[6]",
        "thermo          1000",
        "thermo_modify   lost ignore norm no",
        "",
        "run             1",
        "dump            dmp all custom 5000 post/dump*.rheometer id type x y z vx vy vz fx fy fz omegax omegay omegaz radius",
        f"run             {steps}",
        "",
    ]
    if packing == "insert" and phi_region > 0.4:
        lines.insert(3, f"# NOTE: region volume fraction {phi_region:.3f} > 0.4: random insertion may fall short of it")
    return "\n".join(lines)


def write_liggghts(case, out, packing: str = "insert") -> list[Path]:
    """Write ``in.rheometer``, ``meshes/top.stl`` (and ``packing.data`` for packing="primer") into ``out``."""
    out = Path(out)
    script_text = liggghts_input(case, packing)
    (out / "meshes").mkdir(parents=True, exist_ok=True)
    (out / "post").mkdir(parents=True, exist_ok=True)
    script = out / "in.rheometer"
    script.write_text(script_text)
    stl = out / "meshes" / "top.stl"
    stl.write_text(disc_stl(case.plate_radius, case.gap))
    files = [script, stl]
    if packing == "primer":
        if case.phi <= 0:
            raise ValueError(f"phi = {case.phi!r} is not allowed with packing='primer': there are no particles to write")
        from .dem import pack_gap
        data = out / "packing.data"
        data.write_text(packing_data(case, pack_gap(case.phi, case.plate_radius, case.gap, case.particle_radius,
                                                    seed=case.seed)))
        files.append(data)
    return files


README = """# The primer rheometer case, exported

Case (SI units): see `case.json`. Mesh {mesh}: {cells} cells ({n_r} radial x {n_theta} azimuthal x {nz}).
Rim: `{rim}` (OpenFOAM's `slip` is dv/dr = 0, not traction free: compare with primer's
`solve_swirl(..., rim="{rim}")`; see primer/export.py).

## OpenFOAM (pimpleFoam, transportProperties: OpenFOAM.com v2xxx or OpenFOAM.org <= v9)

    cd openfoam && blockMesh && checkMesh && pimpleFoam
    # torque on the top plate: postProcessing/plateTorque/0/moment.dat (z column)

## LIGGGHTS (DEM only; particles: {packing})

    cd liggghts && liggghts -in in.rheometer      # or lmp_auto / lmp_mpi -in in.rheometer
    # torque of the particles on the top plate: thermo column f_top[6]
"""


def export(case, out, mesh: str = "M1", law=None, rim: str = "slip", packing: str = "insert") -> dict:
    """Write both codes' inputs for ``case`` into ``out``; returns {"openfoam": [...], "liggghts": [...]}."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    of = write_openfoam(case, out / "openfoam", mesh, law, rim)
    lg = write_liggghts(case, out / "liggghts", packing)
    info = dict(case.as_dict(), export_mesh=mesh, export_rim=rim, export_packing=packing,
                export_law=None if law is None else {"k": law.k, "n": law.n, "rate_floor": law.rate_floor})
    (out / "case.json").write_text(json.dumps(info, indent=2))
    c = ogrid_counts(mesh)
    how = "LIGGGHTS inserts them (fix insert/pack)" if packing == "insert" else "primer's packing, packing.data"
    (out / "README.md").write_text(README.format(mesh=mesh, rim=rim, packing=how, **c))
    return {"openfoam": of, "liggghts": lg}


def main(argv=None) -> int:
    from .coupling.rheometer import SuspensionCase

    p = argparse.ArgumentParser(prog="primer export", description="Write the rheometer case as an OpenFOAM case "
                                "(blockMesh O-grid, rotatingWallVelocity, forces) and a LIGGGHTS input script.")
    p.add_argument("--out", type=Path, default=Path("primer-export"), help="output folder (default: %(default)s)")
    p.add_argument("--mesh", default="M1", choices=sorted(OGRID_MESHES), help="O-grid M1–M3 (default: %(default)s)")
    p.add_argument("--phi", type=float, default=SuspensionCase.phi, help="particle volume fraction [-] (default: %(default)s)")
    p.add_argument("--shear-rate", type=float, default=SuspensionCase.shear_rate,
                   help="rim shear rate γ̇_R [1/s] (default: %(default)s)")
    p.add_argument("--t-end", type=float, default=SuspensionCase.t_end, help="end time [s] (default: %(default)s)")
    p.add_argument("--paper", action="store_true", help="the paper's E = 3 GPa and time steps (default: primer's scaled ones)")
    p.add_argument("--power-law", nargs=2, type=float, metavar=("K", "N"), default=None,
                   help="power-law fluid: consistency k [Pa s^n] and index n (default: Newtonian)")
    p.add_argument("--rim", default="slip", choices=sorted(RIMS), help="rim boundary of the fluid (default: %(default)s)")
    p.add_argument("--packing", default="insert", choices=PACKINGS,
                   help="LIGGGHTS particles: 'insert' (fix insert/pack) or 'primer' (primer's packing of this seed "
                        "as packing.data) (default: %(default)s)")
    p.add_argument("--seed", type=int, default=0, help="packing / insertion seed (default: %(default)s)")
    p.add_argument("--quick", action="store_true", help="t_end = 0.01 s (a short test run)")
    args = p.parse_args(argv)
    kw = dict(phi=args.phi, shear_rate=args.shear_rate, t_end=0.01 if args.quick else args.t_end, seed=args.seed)
    try:
        case = SuspensionCase.paper(**kw) if args.paper else SuspensionCase(**kw)
        law = None
        if args.power_law:
            from .rheology import PowerLaw
            law = PowerLaw(k=args.power_law[0], n=args.power_law[1])
        files = export(case, args.out, args.mesh, law, args.rim, args.packing)
    except ValueError as e:
        p.error(str(e))
    c = ogrid_counts(args.mesh)
    print(f"primer export → {args.out}: OpenFOAM case ({args.mesh}: {c['cells']} cells, "
          f"Ω = {ParallelPlate(case.plate_radius, case.gap).angular_velocity(case.shear_rate):.6g} rad/s), "
          f"LIGGGHTS input ({len(files['liggghts'])} files)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
