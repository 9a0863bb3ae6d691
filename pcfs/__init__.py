"""PCFS: the point-contact foot with springs — landing model, controllers, analysis.

Subpackages and modules:

* :mod:`pcfs.landing` — the 1-DOF landing model, the controllers, the simulation;
* :mod:`pcfs.stability` — continuous and sampled stability analysis;
* :mod:`pcfs.errors` — the exception tree rooted at :class:`PcfsError`.
"""

from pcfs.errors import InvalidParameterError, PcfsError, UnknownControllerError

__all__ = ["InvalidParameterError", "PcfsError", "UnknownControllerError"]
__version__ = "0.1.0"
