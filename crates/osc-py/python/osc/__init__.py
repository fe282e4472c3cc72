"""osc: Khatib's operational space framework (Rust core, numpy API).

Robot models (:class:`Model`, :mod:`osc.models`), kinematics, joint-space dynamics
(CRBA, RNEA, ABA, Christoffel symbols), operational-space dynamics (Lambda, mu, p, the
dynamically consistent inverse and null-space projector), orientation representations,
operational-space controllers and the singular configurations of §5.2 (:func:`singularities`,
:class:`PumaSingularities`, :class:`SingularityAwareController`) and macro/mini structures
of §7.1–7.2 (:class:`MacroMini`) and the multi-arm rigs of chapter 8
(:class:`MultiArmRig`, :class:`AugmentedObject`, :class:`VirtualLinkage`,
:class:`MultiArmTracking`, :class:`RapierRig`), following the CS327A lecture notes; :mod:`osc.plot` draws
skeletons and time series with matplotlib (imported only when a plot is drawn).

Quick start::

    import numpy as np, osc
    panda = osc.models.panda()
    q = np.zeros(panda.dof)
    A = panda.mass_matrix(q)                       # (7, 7)
    J = panda.jacobian(q, "flange")                # (6, 7), rows [v; w], base frame
    Lam = panda.task_inertia(q, "flange")          # (6, 6)

Every function accepts numpy arrays or sequences of real numbers and returns new float64
arrays; errors (wrong shapes or dtypes, NaN/inf, unknown frames, singular configurations)
raise :class:`OscError`, a subclass of ``ValueError``. Models are immutable (``with_*`` methods
return modified copies) and may be shared by threads; the long calls release the GIL.
"""

from . import _native
from ._native import *  # noqa: F401,F403
from ._native import MacroMini, Model, OscError, __version__  # noqa: F401
from . import models  # noqa: F401
from . import scenarios  # noqa: F401
from . import plot  # noqa: F401  (matplotlib is imported by its functions, not here)

__all__ = [name for name in dir(_native) if not name.startswith("_")] + [
    "models",
    "scenarios",
    "plot",
    "__version__",
]
