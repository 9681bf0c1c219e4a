"""primer — a teaching-and-verification suite for CFD-DEM of suspensions in a parallel-plate rheometer.

Layers (each imports only those above it): ``analytic``, ``rheology``, ``geometry`` → ``fem``,
``convergence`` → ``dem`` → ``coupling`` → lessons. See the README for the map.
"""
from .geometry import ParallelPlate

__version__ = "0.1.0"
__all__ = ["ParallelPlate", "__version__"]


def __getattr__(name):   # lazy: `from primer import analytic, fem` without importing scikit-fem up front
    import importlib
    if name in {"analytic", "rheology", "geometry", "fem", "convergence", "dem", "coupling", "trackers", "io"}:
        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(name)
