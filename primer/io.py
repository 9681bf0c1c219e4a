"""Output files a person opens elsewhere: legacy-VTK of the fluid on the (r, z) mesh (ParaView)."""
from __future__ import annotations

from pathlib import Path

import numpy as np


def write_mesh_vtk(path, mesh, point_data: dict | None = None, title: str = "primer fluid") -> Path:
    """Legacy ASCII VTK unstructured grid of a triangular (r, z) mesh, with vertex fields.

    point_data: name -> (n_vertices,) scalars or (n_vertices, 3) vectors. Coordinates are written as
    (x, y, z) = (r, z, 0): the meridian plane; ParaView's "Rotational Extrusion" sweeps it round the axis.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    p, t = mesh.p, mesh.t
    n, m = p.shape[1], t.shape[1]
    lines = ["# vtk DataFile Version 3.0", title[:250], "ASCII", "DATASET UNSTRUCTURED_GRID", f"POINTS {n} double"]
    lines += [f"{x:.10e} {y:.10e} 0" for x, y in p.T]
    lines.append(f"CELLS {m} {4 * m}")
    lines += [f"3 {a} {b} {c}" for a, b, c in t.T]
    lines.append(f"CELL_TYPES {m}")
    lines += ["5"] * m
    if point_data:
        lines.append(f"POINT_DATA {n}")
        for name, values in point_data.items():
            v = np.asarray(values, float)
            if v.shape == (n,):
                lines += [f"SCALARS {name} double 1", "LOOKUP_TABLE default"] + [f"{a:.10e}" for a in v]
            elif v.shape == (n, 3):
                lines.append(f"VECTORS {name} double")
                lines += [f"{a:.10e} {b:.10e} {c:.10e}" for a, b, c in v]
            else:
                raise ValueError(f"point_data[{name!r}] has shape {v.shape}: expected ({n},) or ({n}, 3)")
    path.write_text("\n".join(lines) + "\n")
    return path
