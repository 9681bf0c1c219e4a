"""Axisymmetric (r, z) finite elements with scikit-fem: meshes, weak forms, swirl and Navier–Stokes solvers."""
from .mesh import PAPER_MESHES, cell_size, graded_nodes, rheometer_mesh
from .navier_stokes import NavierStokesDiscretisation, NavierStokesResult, solve_navier_stokes
from .newton import NewtonError, newton
from .swirl import SwirlDiscretisation, SwirlResult, TransientResult, solve_swirl, solve_swirl_transient

__all__ = ["PAPER_MESHES", "cell_size", "graded_nodes", "rheometer_mesh", "NavierStokesDiscretisation",
           "NavierStokesResult", "solve_navier_stokes", "NewtonError", "newton", "SwirlDiscretisation",
           "SwirlResult", "TransientResult", "solve_swirl", "solve_swirl_transient"]
