"""primer export: the OpenFOAM dictionaries are valid FoamFile syntax with the right entries; the
LIGGGHTS script uses only known commands and styles, with the case's numbers."""
from __future__ import annotations

import math
import re
import shutil
import subprocess
from pathlib import Path

import pytest

from primer import export as ex
from primer.__main__ import main as primer_main
from primer.coupling.rheometer import SuspensionCase
from primer.geometry import ParallelPlate
from primer.rheology import PowerLaw

# --- a small FoamFile tokenizer and parser ---------------------------------------------------------

_TOKEN = re.compile(r'\s+|//[^\n]*|/\*.*?\*/|"(?:[^"\\]|\\.)*"|[{}()\[\];]|[^\s{}()\[\];"]+', re.S)


class FoamSyntaxError(ValueError):
    pass


def tokenize(text: str) -> list[str]:
    tokens, pos = [], 0
    while pos < len(text):
        m = _TOKEN.match(text, pos)
        if m is None:
            raise FoamSyntaxError(f"cannot tokenize at {text[pos:pos + 20]!r}")
        t = m.group()
        pos = m.end()
        if t.isspace() or t.startswith("//") or t.startswith("/*"):
            continue
        tokens.append(t)
    return tokens


def _value(tokens, i):
    t = tokens[i]
    if t == "(":
        items, i = [], i + 1
        while tokens[i] != ")":
            if tokens[i + 1:i + 2] == ["{"] and tokens[i] not in "({[":     # name { dict } inside a list
                name = tokens[i]
                d, i = _dict(tokens, i + 2, closing="}")
                items.append({"__name__": name, **d})
                continue
            v, i = _value(tokens, i)
            items.append(v)
        return items, i + 1
    if t == "[":
        j = tokens.index("]", i)
        return ("dimensions", tokens[i + 1:j]), j + 1
    if t == "{":
        return _dict(tokens, i + 1, closing="}")
    if t in ")}];":
        raise FoamSyntaxError(f"unexpected {t!r} at token {i}")
    return t, i + 1


def _dict(tokens, i, closing=None):
    d = {}
    while True:
        if i >= len(tokens):
            if closing is None:
                return d, i
            raise FoamSyntaxError("unbalanced: missing '}'")
        if tokens[i] == closing:
            return d, i + 1
        key = tokens[i]
        if key in "{}()[];":
            raise FoamSyntaxError(f"expected a keyword, got {key!r} at token {i}")
        i += 1
        if i < len(tokens) and tokens[i] == "{":
            d[key], i = _dict(tokens, i + 1, closing="}")
            continue
        values = []
        while True:
            if i >= len(tokens):
                raise FoamSyntaxError(f"entry {key!r} has no ';'")
            if tokens[i] == ";":
                i += 1
                break
            if tokens[i] in ")}]":
                raise FoamSyntaxError(f"entry {key!r}: unexpected {tokens[i]!r}")
            v, i = _value(tokens, i)
            values.append(v)
        d[key] = values[0] if len(values) == 1 else values
    return d, i


def parse_foam(text: str) -> dict:
    d, _ = _dict(tokenize(text), 0)
    header = d.get("FoamFile")
    if not isinstance(header, dict) or not {"version", "format", "class", "object"} <= set(header):
        raise FoamSyntaxError("missing or incomplete FoamFile header")
    return d


def test_parser_rejects_broken_syntax():
    good = "FoamFile { version 2.0; format ascii; class dictionary; object x; }\na 1;\n"
    assert parse_foam(good)["a"] == "1"
    for bad in ("FoamFile { version 2.0; format ascii; class dictionary; object x; \n",   # unbalanced brace
                "FoamFile { version 2.0; format ascii; class dictionary; object x; }\na (1 2;\n",
                "FoamFile { version 2.0; format ascii; class dictionary; object x; }\na 1\n",   # no ;
                "a 1;\n"):                                                                    # no header
        with pytest.raises((FoamSyntaxError, IndexError, ValueError)):
            parse_foam(bad)


# --- the exported case -----------------------------------------------------------------------------

@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    out = tmp_path_factory.mktemp("export")
    assert primer_main(["export", "--out", str(out), "--mesh", "M1", "--phi", "0.1", "--shear-rate", "100",
                        "--quick"]) == 0
    return out


FOAM_FILES = ["system/blockMeshDict", "system/controlDict", "system/fvSchemes", "system/fvSolution",
              "constant/transportProperties", "constant/momentumTransport", "constant/turbulenceProperties",
              "0/U", "0/p"]


@pytest.mark.parametrize("rel", FOAM_FILES)
def test_every_dictionary_parses(exported, rel):
    d = parse_foam((exported / "openfoam" / rel).read_text())
    assert d["FoamFile"]["object"] == Path(rel).name


def _blockmesh(path):
    d = parse_foam(path.read_text())
    verts = [tuple(map(float, v)) for v in d["vertices"]]
    items = d["blocks"]
    hexes = []
    for k, tok in enumerate(items):
        if tok == "hex":
            hexes.append((list(map(int, items[k + 1])), list(map(int, items[k + 2]))))
    # the boundary list holds "name { type ...; faces (...); }" entries
    patches = {b["__name__"]: (b["type"], [tuple(map(int, f)) for f in b["faces"]]) for b in d["boundary"]}
    return d, verts, hexes, patches


HEX_FACES = [(0, 3, 2, 1), (4, 5, 6, 7), (0, 1, 5, 4), (1, 2, 6, 5), (2, 3, 7, 6), (3, 0, 4, 7)]


@pytest.mark.parametrize("mesh, theta", [("M1", 32), ("M2", 60), ("M3", 120)])
def test_blockmesh_ogrid(tmp_path, mesh, theta):
    plate = ParallelPlate()
    path = tmp_path / "blockMeshDict"
    path.write_text(ex.blockmesh_dict(plate, mesh))
    d, verts, hexes, patches = _blockmesh(path)
    assert len(verts) == 16 and len(hexes) == 5                   # square core + four outer blocks
    arcs = [e for e in d["edges"] if e == "arc"]
    assert len(arcs) == 8                                          # the rim at z = 0 and z = H
    n_r, n_t, n_z = ex.OGRID_MESHES[mesh]
    counts = [c for _, c in hexes]
    assert all(c[2] == n_z for c in counts)
    assert sum(c[0] for c in counts[1:]) == theta                  # cells around the circumference
    core, outer = counts[0], counts[1]
    assert abs(core[0] / 2 + outer[1] - n_r) <= 0.5                # cells along a radius
    assert sum(c[0] * c[1] * c[2] for c in counts) == ex.ogrid_counts(mesh)["cells"]
    # right-handed hexes (positive volume) and every outer vertex on the circle r = R
    for vs, _ in hexes:
        p = [verts[v] for v in vs]
        e1 = [p[1][k] - p[0][k] for k in range(3)]
        e2 = [p[3][k] - p[0][k] for k in range(3)]
        e3 = [p[4][k] - p[0][k] for k in range(3)]
        vol = (e1[1] * e2[2] - e1[2] * e2[1]) * e3[0] + (e1[2] * e2[0] - e1[0] * e2[2]) * e3[1] \
            + (e1[0] * e2[1] - e1[1] * e2[0]) * e3[2]
        assert vol > 0
    for v in verts[4:8] + verts[12:16]:
        assert math.hypot(v[0], v[1]) == pytest.approx(plate.radius, rel=1e-12)
    assert {v[2] for v in verts} == {0.0, plate.gap}
    # the faces that belong to one block only are exactly the patch faces; every face points outward
    count = {}
    for vs, _ in hexes:
        for f in HEX_FACES:
            key = frozenset(vs[k] for k in f)
            count[key] = count.get(key, 0) + 1
    boundary = {k for k, n in count.items() if n == 1}
    listed = [frozenset(f) for _, faces in patches.values() for f in faces]
    assert len(listed) == len(set(listed)) == 14 and set(listed) == boundary
    assert set(patches) == {"top", "bottom", "rim"}
    assert [len(patches[k][1]) for k in ("top", "bottom", "rim")] == [5, 5, 4]
    for name, (_, faces) in patches.items():
        for f in faces:
            p = [verts[v] for v in f]
            a = [p[1][k] - p[0][k] for k in range(3)]
            b = [p[2][k] - p[1][k] for k in range(3)]
            n = (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])
            c = [sum(q[k] for q in p) / 4 for k in range(3)]
            outward = {"top": (0, 0, 1), "bottom": (0, 0, -1), "rim": (c[0], c[1], 0)}[name]
            assert sum(n[k] * outward[k] for k in range(3)) > 0, (name, f)


def test_velocity_boundary_conditions(exported):
    u = parse_foam((exported / "openfoam/0/U").read_text())["boundaryField"]
    top = u["top"]
    assert top["type"] == "rotatingWallVelocity"
    assert top["origin"] == ["0", "0", "0"] and top["axis"] == ["0", "0", "1"]
    assert float(top["omega"]) == pytest.approx(ParallelPlate().angular_velocity(100.0), rel=1e-14)
    assert u["bottom"]["type"] == "noSlip" and u["rim"]["type"] == "slip"
    wall = parse_foam(ex.velocity_field(SuspensionCase(shear_rate=37.0), rim="wall"))["boundaryField"]
    assert wall["rim"]["type"] == "noSlip"
    assert float(wall["top"]["omega"]) == pytest.approx(ParallelPlate().angular_velocity(37.0), rel=1e-14)
    p = parse_foam((exported / "openfoam/0/p").read_text())
    assert p["FoamFile"]["class"] == "volScalarField" and set(p["boundaryField"]) == {"top", "bottom", "rim"}


def test_control_dict_forces_on_the_top_plate(exported):
    c = parse_foam((exported / "openfoam/system/controlDict").read_text())
    assert c["application"] == "pimpleFoam"
    assert float(c["endTime"]) == pytest.approx(0.01) and float(c["deltaT"]) == SuspensionCase().cfd_dt
    f = c["functions"]["plateTorque"]
    assert f["type"] == "forces" and f["patches"] == ["top"] and f["CofR"] == ["0", "0", "0"]
    assert f["rho"] == "rhoInf" and float(f["rhoInf"]) == 1000.0


def test_transport_properties(exported):
    t = parse_foam((exported / "openfoam/constant/transportProperties").read_text())
    assert t["transportModel"] == "Newtonian"
    assert float(t["nu"][1]) == pytest.approx(1e-6, rel=1e-14)
    pl = parse_foam(ex.transport_properties(SuspensionCase(), PowerLaw(k=0.2, n=0.4)))
    c = pl["powerLawCoeffs"]
    assert pl["transportModel"] == "powerLaw"
    assert float(c["k"][1]) == pytest.approx(0.2 / 1000) and float(c["n"][1]) == 0.4
    assert float(c["nuMin"][1]) < float(c["nuMax"][1])
    s = parse_foam((exported / "openfoam/system/fvSolution").read_text())
    assert "pRefCell" in s["PIMPLE"] and "p" in s["solvers"] and '"(U|UFinal)"' in s["solvers"]


# --- LIGGGHTS ----------------------------------------------------------------------------------------

#: commands of LIGGGHTS-PUBLIC 3.x (its doc/Section_commands), and the fix/compute styles we allow
LIGGGHTS_COMMANDS = {"atom_style", "atom_modify", "boundary", "newton", "communicate", "units", "region", "create_box",
                     "neighbor", "neigh_modify", "fix", "unfix", "pair_style", "pair_coeff", "timestep", "compute",
                     "compute_modify", "thermo_style", "thermo", "thermo_modify", "dump", "dump_modify", "run",
                     "variable", "print", "echo", "log", "processors", "read_data", "read_restart", "write_restart",
                     "soft_particles", "hard_particles"}   # the last two: LIGGGHTS Input commands (E outside 5e6–1e9 Pa)
FIX_STYLES = {"property/global", "gravity", "wall/gran", "mesh/surface", "mesh/surface/stress", "move/mesh",
              "particletemplate/sphere", "particledistribution/discrete", "insert/pack", "nve/sphere",
              "check/timestep/gran"}
COMPUTE_STYLES = {"erotate/sphere"}
REGION_STYLES = {"block", "cylinder"}


def _commands(script: str):
    for raw in script.splitlines():
        line = raw.split("#", 1)[0].strip()
        if line:
            yield line.split()


def test_liggghts_uses_only_known_commands(exported):
    script = (exported / "liggghts/in.rheometer").read_text()
    fixes, regions = {}, set()
    for words in _commands(script):
        assert words[0] in LIGGGHTS_COMMANDS, words
        if words[0] == "compute":
            assert words[3] in COMPUTE_STYLES, words
        if words[0] == "region":
            assert words[2] in REGION_STYLES, words
            regions.add(words[1])
        if words[0] == "fix":
            assert words[3] in FIX_STYLES, words
            # every fix or region a fix refers to is defined before it
            refs = []
            if "meshes" in words:
                n = int(words[words.index("n_meshes") + 1])
                refs += words[words.index("meshes") + 1:words.index("meshes") + 1 + n]
            if words[3] == "move/mesh":
                refs.append(words[words.index("mesh") + 1])
            if "distributiontemplate" in words:
                refs.append(words[words.index("distributiontemplate") + 1])
            if words[3] == "particledistribution/discrete":      # seed, number of templates, template id, weight
                refs.append(words[6])
            assert all(r in fixes for r in refs), (refs, words)
            if "region" in words[4:]:
                assert words[words.index("region", 4) + 1] in regions, words
            fixes[words[1]] = words
    assert f"f_top[6]" in script and fixes["top"][3] == "mesh/surface/stress"
    props = {w[4]: w[5:] for w in fixes.values() if w[3] == "property/global"}
    case = SuspensionCase()
    assert float(props["youngsModulus"][1]) == case.youngs_modulus
    assert float(props["poissonsRatio"][1]) == case.poisson_ratio
    assert props["coefficientRestitution"][:2] == ["peratomtypepair", "1"] and float(props["coefficientRestitution"][2]) == 0.9
    assert float(props["coefficientFriction"][2]) == case.friction
    assert "pair_style      gran model hertz tangential history" in script
    assert script.count("wall/gran model hertz tangential history") == 3
    spin = next(w for w in fixes.values() if w[3] == "move/mesh")
    omega = ParallelPlate().angular_velocity(100.0)
    assert spin[6] == "rotate" and spin[spin.index("axis") + 1:spin.index("axis") + 4] == ["0.0", "0.0", "1.0"]
    assert float(spin[spin.index("period") + 1]) == pytest.approx(2 * math.pi / omega, rel=1e-14)
    ins = next(w for w in fixes.values() if w[3] == "insert/pack")
    r_ins, z_lo, z_hi, phi_region = ex.insertion_region(SuspensionCase(phi=0.1), skin=0.2 * 200e-6)
    assert float(ins[ins.index("volumefraction_region") + 1]) == pytest.approx(phi_region, rel=1e-12)
    # the region's volume fraction puts phi = 0.1 into the whole gap, R x H
    assert phi_region * math.pi * r_ins**2 * (z_hi - z_lo) == pytest.approx(0.1 * math.pi * 15e-3**2 * 0.5e-3)
    assert z_hi < 0.5e-3 - 100e-6                                  # clear of the top mesh
    seeds = [int(w[4]) for w in fixes.values() if w[3] in ("particletemplate/sphere", "particledistribution/discrete")]
    seeds.append(int(ins[ins.index("seed") + 1]))
    assert all(s > 10000 and all(s % k for k in range(2, int(s**0.5) + 1)) for s in seeds)   # LIGGGHTS: primes
    runs = [int(w[1]) for w in _commands(script) if w[0] == "run"]
    assert runs[-1] == round(0.01 / case.dem_time_step)
    # written with 15 significant digits
    assert float(next(w for w in _commands(script) if w[0] == "timestep")[1]) == pytest.approx(case.dem_time_step, rel=1e-14)


def test_top_plate_stl(exported):
    stl = (exported / "liggghts/meshes/top.stl").read_text()
    assert stl.startswith("solid top") and stl.rstrip().endswith("endsolid top")
    verts = [tuple(map(float, l.split()[1:])) for l in stl.splitlines() if l.strip().startswith("vertex")]
    assert len(verts) == 3 * 72 and stl.count("facet normal") == 72
    assert all(v[2] == pytest.approx(0.5e-3) for v in verts)
    # the polygon covers the plate: its inscribed circle is the plate radius
    rim = max(math.hypot(v[0], v[1]) for v in verts)
    assert rim * math.cos(math.pi / 72) == pytest.approx(15e-3, rel=1e-8)


def test_export_rejects_bad_input(tmp_path, capsys):
    with pytest.raises(SystemExit):
        primer_main(["export", "--out", str(tmp_path), "--phi", "0.7"])
    assert "phi = 0.7 is not allowed" in capsys.readouterr().err
    with pytest.raises(ValueError, match="mesh = 'M4' is not allowed"):
        ex.ogrid_counts("M4")
    with pytest.raises(ValueError, match="rim = 'free' is not allowed"):
        ex.velocity_field(SuspensionCase(), rim="free")


# --- optional: the real tools (skipped unless installed, e.g. Debian's `openfoam` and `liggghts`) -----

def _foam(args, case, timeout=300):
    """Run an OpenFOAM utility in ``case``, sourcing the installation's etc/bashrc when it is not set up."""
    import glob
    import os
    import shlex
    cmd = " ".join(shlex.quote(a) for a in args)
    rc = None if os.environ.get("WM_PROJECT_DIR") else next(
        iter(sorted(glob.glob("/usr/share/openfoam/etc/bashrc") + glob.glob("/usr/lib/openfoam/*/etc/bashrc")
                    + glob.glob("/opt/openfoam*/etc/bashrc"))), None)
    script = (f"source {shlex.quote(rc)} >/dev/null 2>&1; " if rc else "") + cmd
    return subprocess.run(["bash", "-c", script], cwd=case, capture_output=True, text=True, timeout=timeout)


@pytest.mark.skipif(shutil.which("blockMesh") is None, reason="OpenFOAM's blockMesh is not on PATH")
def test_openfoam_runs_the_case(exported, tmp_path):
    """blockMesh builds the O-grid, checkMesh accepts it, pimpleFoam spins the fluid up to Eq 8's torque."""
    case = tmp_path / "of"
    shutil.copytree(exported / "openfoam", case)
    r = _foam(["blockMesh"], case)
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    assert "nCells: 1664" in r.stdout
    r = _foam(["checkMesh"], case)
    assert r.returncode == 0 and "Mesh OK." in r.stdout, r.stdout[-2000:]
    ctrl = case / "system/controlDict"
    ctrl.write_text(re.sub(r"endTime\s+[^;]+;", "endTime         0.4;", ctrl.read_text()))   # 1.6 H^2/nu: steady
    r = _foam(["pimpleFoam"], case, timeout=600)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-2000:]
    last = (case / "postProcessing/plateTorque/0/moment.dat").read_text().strip().splitlines()[-1]
    t_z = float(re.findall(r"\(([^)]*)\)", last)[0].split()[2])
    omega = ParallelPlate().angular_velocity(100.0)
    eq8 = math.pi * omega * 1e-3 * 15e-3**4 / (2 * 0.5e-3)
    # the fluid resists the plate (negative moment); M1's 32-gon rim and slip give about -1.3 %
    assert t_z < 0 and abs(-t_z / eq8 - 1) < 0.02, (t_z, eq8)


@pytest.mark.skipif(not any(shutil.which(x) for x in ("liggghts", "lmp_auto")), reason="LIGGGHTS is not on PATH")
def test_liggghts_runs_the_script(exported, tmp_path):
    exe = shutil.which("liggghts") or shutil.which("lmp_auto")
    run = tmp_path / "lg"
    shutil.copytree(exported / "liggghts", run)
    script = (run / "in.rheometer").read_text()
    (run / "in.rheometer").write_text(re.sub(r"run\s+\d+\s*$", "run             100\n", script.rstrip()))
    r = subprocess.run([exe, "-in", "in.rheometer"], cwd=run, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0 and "ERROR" not in r.stdout, r.stdout[-3000:]
    inserted = int(re.search(r"inserted (\d+) particle templates", r.stdout).group(1))
    expected = 0.1 * math.pi * 15e-3**2 * 0.5e-3 / (4 / 3 * math.pi * 100e-6**3)       # primer's count
    assert abs(inserted / expected - 1) < 0.01, inserted


@pytest.mark.skipif(shutil.which("blockMesh") is None, reason="OpenFOAM's blockMesh is not on PATH")
@pytest.mark.parametrize("mesh", ["M2", "M3"])
def test_blockmesh_builds_the_finer_ogrids(tmp_path, mesh):
    case = tmp_path / mesh
    ex.write_openfoam(SuspensionCase(phi=0.0), case, mesh=mesh)
    r = _foam(["blockMesh"], case)
    assert r.returncode == 0 and f"nCells: {ex.ogrid_counts(mesh)['cells']}" in r.stdout, r.stdout[-2000:]
    r = _foam(["checkMesh"], case)
    assert r.returncode == 0 and "Mesh OK." in r.stdout, r.stdout[-2000:]


@pytest.fixture(scope="module")
def exported_primer_packing(tmp_path_factory):
    out = tmp_path_factory.mktemp("export_primer")
    assert primer_main(["export", "--out", str(out), "--phi", "0.1", "--packing", "primer", "--seed", "3", "--quick"]) == 0
    return out / "liggghts"


def test_primer_packing_data_file(exported_primer_packing):
    from primer.dem import pack_gap

    script = (exported_primer_packing / "in.rheometer").read_text()
    words = [w[0] for w in _commands(script)]
    assert "read_data" in words and "create_box" not in words and "insert/pack" not in script
    assert all(w in LIGGGHTS_COMMANDS for w in words)
    text = (exported_primer_packing / "packing.data").read_text()
    head, rest = text.split("\nAtoms\n", 1)
    atoms_txt, vel_txt = rest.split("\nVelocities\n", 1)
    n = int(re.search(r"(\d+) atoms", head).group(1))
    atoms = [list(map(float, l.split())) for l in atoms_txt.strip().splitlines()]
    vels = [list(map(float, l.split())) for l in vel_txt.strip().splitlines()]
    ref = pack_gap(0.1, 15e-3, 0.5e-3, 100e-6, seed=3)
    assert n == len(atoms) == len(vels) == len(ref.pos)
    omega = ParallelPlate().angular_velocity(100.0)
    for a, v, p in zip(atoms[:200], vels[:200], ref.pos[:200]):
        assert a[1:4] == [1.0, 200e-6, 1000.0] and a[4:] == pytest.approx(list(p), abs=1e-15)
        x, y, z = a[4:]
        assert v[1:4] == pytest.approx([-omega * z / 0.5e-3 * y, omega * z / 0.5e-3 * x, 0.0], abs=1e-14)
        assert math.hypot(x, y) <= 15e-3 - 100e-6 * (1 - 1e-6) and 100e-6 * (1 - 1e-6) <= z <= 0.5e-3 - 100e-6 * (1 - 1e-6)


@pytest.mark.skipif(not any(shutil.which(x) for x in ("liggghts", "lmp_auto")), reason="LIGGGHTS is not on PATH")
def test_liggghts_reads_primer_packing(exported_primer_packing, tmp_path):
    exe = shutil.which("liggghts") or shutil.which("lmp_auto")
    run = tmp_path / "lg"
    shutil.copytree(exported_primer_packing, run)
    script = (run / "in.rheometer").read_text()
    (run / "in.rheometer").write_text(re.sub(r"run\s+\d+\s*$", "run             50\n", script.rstrip()))
    r = subprocess.run([exe, "-in", "in.rheometer"], cwd=run, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0 and "ERROR" not in r.stdout, r.stdout[-3000:]
    n = int(re.search(r"(\d+) atoms", (run / "packing.data").read_text()).group(1))
    assert re.search(rf"^\s+{n} atoms", r.stdout, re.M)
    last = [l.split() for l in r.stdout.splitlines() if re.match(r"^\s+\d+\s+\d+\s", l)][-1]
    assert int(last[1]) == n                                   # no particle lost
