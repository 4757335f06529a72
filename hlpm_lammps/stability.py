"""Numerical stability limit: the model's own omega_max from its assembled Hessian.

For laws without a closed form (e.g. alpha-beta with nu < -0.2): eigsh finds the largest
eigenvalue of K / m, K = -dF/dx assembled by :func:`statics.hessian`.
"""

import numpy as np
import scipy.sparse.linalg as spla


def numerical_omega_max(structure):
    """omega_max (rad/s) of a model.Structure (or a Model) from its assembled stiffness."""
    from .statics import hessian

    K, _ = hessian(structure)
    # a fixed start vector: eigsh's default is random, and dt would change in its last digits run to run
    lam = spla.eigsh(K, k=1, which="LA", return_eigenvectors=False, tol=1e-10, v0=np.ones(K.shape[0]))[0]
    return float(np.sqrt(lam / structure.mass))
