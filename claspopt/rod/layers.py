"""Boundary layers of the rod on a cylinder (SI Sec. 4.B).

The paper measures the touch-down boundary layer ``lambda1`` in FEM by the 5 % criterion
SI eq:boundary_layer_thickness_FEM and fits ``lambda = 1/(2.63 sqrt(n))``; the elastica length
is ``sqrt(Bbar/|n|)`` (SI eq:boundary_layer_thickness), ``= 1/(4 sqrt(n))`` with
``Bbar = 1/16``.

Asymptotic ratio (derived here). For a long free part the rod near touch-down lies on the
separatrix of SI eq:elastica: with ``delta`` the angle between the tangent and the force,
``tan(delta/4) = tan(delta0/4) exp(-x/lambda)`` at distance ``x`` from touch-down, and
``|n| - n3 = |n| (1 - cos delta)``. Curvature continuity (SI eq:BC_u2_free) fixes
``kappa(s1) = (2/lambda) sin(delta0/2) = 1``. The 5 % criterion
``sin^2(delta1/2) = eps sin^2(delta0/2)`` then gives

    lambda1 / lambda = ln[ tan(delta0/4) / tan(delta1/4) ],   sin(delta0/2) = lambda/2,

which tends to ``ln(1/sqrt(eps)) = ln(20)/2 = 1.4979`` as ``lambda -> 0`` (high load); expanding
``delta0 ~ lambda + lambda^3/24`` and ``delta1 ~ sqrt(eps) lambda (1 + eps lambda^2/24)`` gives

    lambda1 / lambda = ln(1/eps)/2 + (1 - eps) lambda^2 / 16 + O(lambda^4).

The paper's FEM fit corresponds to ``lambda1/lambda = 4/2.63 = 1.521``.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["separatrix_ratio", "ASYMPTOTIC_RATIO", "LAYER_CORRECTION", "FEM_FIT_RATIO",
           "layer_table"]

#: lambda1/lambda for lambda -> 0 with the paper's eps = 0.05
ASYMPTOTIC_RATIO = 0.5 * math.log(20.0)
#: coefficient of lambda^2 in the expansion of lambda1/lambda (eps = 0.05)
LAYER_CORRECTION = (1 - 0.05) / 16
#: lambda1/lambda implied by the paper's FEM fit lambda = 1/(2.63 sqrt(n)) with Bbar = 1/16
FEM_FIT_RATIO = 4.0 / 2.63


def separatrix_ratio(lam: float | np.ndarray, eps: float = 0.05) -> float | np.ndarray:
    """``lambda1/lambda`` on the separatrix with unit touch-down curvature (module docstring).

    Parameters
    ----------
    lam:
        Elastica length ``sqrt(Bbar/|n|)`` (SI eq:boundary_layer_thickness), ``0 < lam <= 2``.
    eps:
        The criterion of SI eq:boundary_layer_thickness_FEM.
    """
    lam = np.asarray(lam, dtype=float)
    if np.any(lam <= 0) or np.any(lam > 2):
        raise ValueError("the separatrix meets unit curvature only for 0 < lambda <= 2")
    d0 = 2 * np.arcsin(lam / 2)
    d1 = 2 * np.arcsin(np.sqrt(eps) * np.sin(d0 / 2))
    out = np.log(np.tan(d0 / 4) / np.tan(d1 / 4))
    return float(out) if out.ndim == 0 else out


def layer_table(results: list) -> list[dict[str, float]]:
    """Rows ``|n|, lambda1, sqrt(Bbar/|n|), 1/(2.63 sqrt|n|), separatrix prediction`` from
    admissible arc :class:`~claspopt.result.Result` objects that carry ``lambda1``."""
    rows = []
    for r in results:
        if "lambda1" not in r.values:
            continue
        lam = r.values["lambda_elastica"]
        rows.append({
            "f_z": r.values["f_z"], "n": r.values["internal_force_norm"],
            "lambda1": r.values["lambda1"], "lambda_elastica": lam,
            "lambda_fem_fit": r.values["lambda_fem_fit"],
            "lambda1_separatrix": lam * separatrix_ratio(min(lam, 2.0)),
        })
    return rows
