"""Ring force and stiffness of a set (paper Eq. 6, 13-15): the ball blocks B_j = dA_j/dq, the force
of one bearing on the shaft with its quasi-static tangent K = sum_j B_j^T H_j (I - G_j) B_j, and
:func:`stiffness_matrix` of a solved :class:`~.quasistatic.SetResult`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .balls import _Context

if TYPE_CHECKING:  # annotations only: quasistatic imports this module
    from .quasistatic import SetResult


def _b_matrices(ctx: _Context, cpsi=None, spsi=None) -> np.ndarray:
    """B_j = dA_j/dq_loc, shape (n, 2, 5)."""
    c = ctx.cpsi if cpsi is None else cpsi
    s = ctx.spsi if spsi is None else spsi
    n = c.shape[0]
    b = np.zeros((n, 2, 5))
    b[:, 0, 0] = 1.0
    b[:, 0, 3] = ctx.Ri * s
    b[:, 0, 4] = -ctx.Ri * c
    b[:, 1, 1] = c
    b[:, 1, 2] = s
    return b


def _ring_force_and_stiffness(ctx: _Context, balls) -> tuple[np.ndarray, np.ndarray]:
    """Local force of ONE bearing on the shaft and its tangent K = -dF/dq (paper Eq. 6, 13)."""
    qi, si, ci = balls["qi"], balls["si"], balls["ci"]
    b = _b_matrices(ctx)
    f = np.stack([-qi * si, -qi * ci], axis=1)                       # (n, 2)
    force = np.einsum("nak,na->k", b, f)
    stiff = np.einsum("nak,nab,nbl->kl", b, balls["w"], b)
    return force, stiff


def stiffness_matrix(result: SetResult, which: str = "shaft") -> np.ndarray:
    """5x5 stiffness of the set at its operating point (paper Eq. 13-15), global, -dF/dq.

    ``which="shaft"``: as the shaft feels it (default); ``"contact"``: both rings held."""
    if which == "shaft":
        return result.stiffness.copy()
    if which == "contact":
        return result.contact_stiffness.copy()
    raise ValueError(f"which = {which!r}: allowed 'shaft' or 'contact'")
