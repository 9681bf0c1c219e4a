"""Unresolved CFD-DEM coupling: drag laws, void fraction and exchange kernels, the volume-averaged
fluid (set II / model A) and the coupled rheometer driver."""
from .._threads import prefer_openmp as _prefer_openmp

_prefer_openmp()
from .drag import (LAWS, di_felice, di_felice_drag_coefficient, di_felice_exponent, drag_law,
                   particle_reynolds, schiller_naumann, stokes, terminal_velocity)
from .fluid import VolumeAveragedFluid
from .kernel import CouplingKernel, build_kernel, cylindrical, vertex_volumes

__all__ = ["LAWS", "di_felice", "di_felice_drag_coefficient", "di_felice_exponent", "drag_law",
           "particle_reynolds", "schiller_naumann", "stokes", "terminal_velocity", "VolumeAveragedFluid",
           "CouplingKernel", "build_kernel", "cylindrical", "vertex_volumes"]
