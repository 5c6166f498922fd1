"""The numba pass of the whole-machine constraints (:class:`~stewart_pin.design.constraints.MachineConstraints`).

Private: imported by :mod:`stewart_pin.design.constraints` on the first compiled
evaluation, so that importing the package does not load numba. The same hierarchy of
blocks, the same bounds and the same refinement as the numpy route of
``constraints._BlockBounds`` (the module docstring of :mod:`stewart_pin.design.constraints`
derives them; this file uses its symbols), evaluated per item instead of per array:

- a *node* is one block of the hierarchy (its global index ``g`` in the levels laid end to
  end, ``child[g]`` its first sub-block and ``count[g]`` how many, 0 at single samples);
  ``stack`` is the most nodes pending at once (depth first: the largest count times the
  number of levels, plus the four body pairs of a clearance root);
- for each candidate and each root item (top-level block x designed leg, leg pair or the
  six electric legs) the bound is computed at the root; a node whose bound could cross
  the candidate's threshold (``_crosses``: the limit, or the branch and bound's value) is
  replaced by its sub-blocks, depth first, down to single samples, where the bound is the
  value itself. The worst bound over the leaves is what the numpy route's recursive
  replacement gives (a min of mins, or a max of maxes), NaN propagating as in numpy.

No fastmath: every expression is the numpy route's, in its order, so the values agree to
rounding (the tests: 1e-12 relative, the same verdicts). ``nogil``: a caller may run
batches in threads.
"""

from __future__ import annotations

import math

import numba
import numpy as np

__all__ = ["per_leg_worst", "clearance_worst", "condition_worst", "STROKE", "UJOINT", "SPHERICAL"]

STROKE, UJOINT, SPHERICAL = 0, 1, 2

_jit = numba.njit(cache=True, error_model="numpy", nogil=True)


@_jit
def _nmin(a, b):
    """``np.minimum``: NaN if either is."""
    if a != a or b != b:
        return math.nan
    return a if a < b else b


@_jit
def _nmax(a, b):
    """``np.maximum``: NaN if either is."""
    if a != a or b != b:
        return math.nan
    return a if a > b else b


@_jit
def _worse(worst, v, lower):
    """The worse of the running ``worst`` and ``v`` (lower bound: the smaller; NaN sticks)."""
    if worst != worst or v != v:
        return math.nan
    if lower:
        return v if v < worst else worst
    return v if v > worst else worst


@_jit
def _crosses(v, limit, lower):
    """``_BlockBounds._crosses``: whether the bound ``v`` could cross ``limit``."""
    tol = 1e-9 * max(1.0, abs(limit))
    return v < limit + tol if lower else v > limit - tol


@_jit
def _push(stack, top, g, child, count):
    """Node ``g``'s sub-blocks onto ``stack`` above ``top``: the new top."""
    for c in range(count[g]):
        stack[top] = child[g] + c
        top += 1
    return top


@_jit
def _leg_state(g, leg, rep, centre, dP, dR, P, R, base, plat):
    """``_BlockBounds._legs_at`` for one node and flat leg: (length, n, R^T n, ds, dn, dR)."""
    k = rep[g]
    p0, p1, p2 = plat[leg, 0], plat[leg, 1], plat[leg, 2]
    d0 = P[k, 0] + (R[k, 0, 0] * p0 + R[k, 0, 1] * p1 + R[k, 0, 2] * p2) - base[leg, 0]
    d1 = P[k, 1] + (R[k, 1, 0] * p0 + R[k, 1, 1] * p1 + R[k, 1, 2] * p2) - base[leg, 1]
    d2 = P[k, 2] + (R[k, 2, 0] * p0 + R[k, 2, 1] * p1 + R[k, 2, 2] * p2) - base[leg, 2]
    length = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
    n = (d0 / length, d1 / length, d2 / length)
    e0, e1, e2 = p0 - centre[g, 0], p1 - centre[g, 1], p2 - centre[g, 2]
    ds = dP[g] + dR[g] * math.sqrt(e0 * e0 + e1 * e1 + e2 * e2)
    dn = _nmin(math.pi, ds / _nmax(length - ds, 1e-12))
    nt = (n[0] * R[k, 0, 0] + n[1] * R[k, 1, 0] + n[2] * R[k, 2, 0],
          n[0] * R[k, 0, 1] + n[1] * R[k, 1, 1] + n[2] * R[k, 2, 1],
          n[0] * R[k, 0, 2] + n[1] * R[k, 1, 2] + n[2] * R[k, 2, 2])
    return length, n, nt, ds, dn, dR[g]


@_jit
def _angle(a0, a1, a2, b):
    """``feasibility.angle_between``: atan2(|a x b|, a . b)."""
    cx = a1 * b[2] - a2 * b[1]
    cy = a2 * b[0] - a0 * b[2]
    cz = a0 * b[1] - a1 * b[0]
    return math.atan2(math.sqrt(cx * cx + cy * cy + cz * cz), a0 * b[0] + a1 * b[1] + a2 * b[2])


@_jit
def _leg_bound(kind, g, leg, rep, centre, dP, dR, P, R, base, plat, lmin, lmax, home):
    """``_BlockBounds._leg_bound`` of a stroke or joint-angle constraint."""
    length, n, nt, ds, dn, dr = _leg_state(g, leg, rep, centre, dP, dR, P, R, base, plat)
    if kind == STROKE:
        return _nmin(length - lmin[leg], lmax[leg] - length) - ds
    if kind == UJOINT:
        return _angle(home[leg, 0], home[leg, 1], home[leg, 2], n) + dn
    growth = 2.0 * math.asin(_nmin(1.0, 0.5 * dr))
    return _angle(home[leg, 0], home[leg, 1], home[leg, 2], nt) + dn + growth


@_jit
def per_leg_worst(kind, lower, thr, slots, per, roots, stack_size, rep, centre, dP, dR, child, count, P, R,
                  base, plat, lmin, lmax, home):
    """(M,) the worst bound of a per-leg constraint ``kind`` (:data:`STROKE`,
    :data:`UJOINT`, :data:`SPHERICAL`) per candidate over the designed legs ``slots`` of
    each (flat leg ``per m + slot``), from the nodes ``roots`` down (``_BlockBounds._per_leg``)."""
    M = thr.shape[0]
    out = np.empty(M)
    stack = np.empty(stack_size, dtype=np.int64)
    for m in range(M):
        worst = math.inf if lower else -math.inf
        for r in range(roots.shape[0]):
            for s in range(slots.shape[0]):
                leg = per * m + slots[s]
                stack[0] = roots[r]
                top = 1
                while top > 0:
                    top -= 1
                    g = stack[top]
                    v = _leg_bound(kind, g, leg, rep, centre, dP, dR, P, R, base, plat, lmin, lmax, home)
                    if count[g] > 0 and _crosses(v, thr[m], lower):
                        top = _push(stack, top, g, child, count)
                    else:
                        worst = _worse(worst, v, lower)
        out[m] = worst
    return out


@_jit
def _interval_distance(r0, r1, r2, ni, nj, a0, a1, b0, b1):
    """``feasibility.interval_distance`` of two segments (scalars, the same steps)."""
    b = ni[0] * nj[0] + ni[1] * nj[1] + ni[2] * nj[2]
    c = ni[0] * r0 + ni[1] * r1 + ni[2] * r2
    f = nj[0] * r0 + nj[1] * r1 + nj[2] * r2
    cx = ni[1] * nj[2] - ni[2] * nj[1]
    cy = ni[2] * nj[0] - ni[0] * nj[2]
    cz = ni[0] * nj[1] - ni[1] * nj[0]
    den = cx * cx + cy * cy + cz * cz
    line = -math.inf if den <= 1e-24 else (b * f - c) / den
    sigma = _nmin(_nmax(line, a0), a1)
    tau = f + b * sigma
    tau_c = _nmin(_nmax(tau, b0), b1)
    s = sigma if tau_c == tau else _nmin(_nmax(b * tau_c - c, a0), a1)
    w0 = s * ni[0] + r0 - tau_c * nj[0]
    w1 = s * ni[1] + r1 - tau_c * nj[1]
    w2 = s * ni[2] + r2 - tau_c * nj[2]
    return math.sqrt(w0 * w0 + w1 * w1 + w2 * w2)


@_jit
def _moves(shape, length, ds, dn):
    """``constraints._moves``: the (tube, rod) displacement bounds of a leg over a block."""
    rod = ds if shape[3] <= 2.0 * (length - ds) else ds + shape[3] * dn
    return shape[1] * dn, rod


@_jit
def _body(shape, length, k):
    """Body ``k`` (0 tube, 1 rod) of a leg: its interval on the axis and its radius."""
    if k == 0:
        return 0.0, shape[1], shape[0]
    return length - shape[3], length, shape[2]


@_jit
def clearance_worst(lower, screen, thr, first, second, per, roots, stack_size, rep, centre, dP, dR, child, count, P, R,
                    base, plat, shapes):
    """(M,) the smallest clearance bound per candidate over the leg pairs ``first[q]``,
    ``second[q]`` (slots) of each, from the nodes ``roots`` down: at a root the two legs'
    whole axes (``screen``; else the four body pairs at once: the exact values at single
    samples), where that could cross the four body pairs, and each body pair that could
    cross refined on its own (``_BlockBounds._clearance``)."""
    M = thr.shape[0]
    out = np.empty(M)
    stack = np.empty(stack_size, dtype=np.int64)
    bodies = np.empty(stack_size, dtype=np.int64)
    for m in range(M):
        worst = math.inf
        for r in range(roots.shape[0]):
            g0 = roots[r]
            for q in range(first.shape[0]):
                i, j = per * m + first[q], per * m + second[q]
                si, sj = shapes[i], shapes[j]
                li, ni, _, dsi, dni, _ = _leg_state(g0, i, rep, centre, dP, dR, P, R, base, plat)
                lj, nj, _, dsj, dnj, _ = _leg_state(g0, j, rep, centre, dP, dR, P, R, base, plat)
                mi, mj = _moves(si, li, dsi, dni), _moves(sj, lj, dsj, dnj)
                r0, r1, r2 = base[i, 0] - base[j, 0], base[i, 1] - base[j, 1], base[i, 2] - base[j, 2]
                axis = _interval_distance(r0, r1, r2, ni, nj, _nmin(0.0, li - si[3]), _nmax(li, si[1]),
                                          _nmin(0.0, lj - sj[3]), _nmax(lj, sj[1]))
                v = (axis - _nmax(si[0], si[2]) - _nmax(sj[0], sj[2]) - _nmax(mi[0], mi[1])
                     - _nmax(mj[0], mj[1]))
                if screen and not _crosses(v, thr[m], lower):
                    worst = _worse(worst, v, lower)
                    continue
                top, cur = 0, g0
                for body in range(4):  # the body pair 2 k_i + k_j at the root
                    stack[top], bodies[top] = g0, body
                    top += 1
                while top > 0:
                    top -= 1
                    g, body = stack[top], bodies[top]
                    ki, kj = body // 2, body % 2
                    if g != cur:  # the legs at this node (the root's are at hand)
                        cur = g
                        li, ni, _, dsi, dni, _ = _leg_state(g, i, rep, centre, dP, dR, P, R, base, plat)
                        lj, nj, _, dsj, dnj, _ = _leg_state(g, j, rep, centre, dP, dR, P, R, base, plat)
                        mi, mj = _moves(si, li, dsi, dni), _moves(sj, lj, dsj, dnj)
                    a0, a1, ri = _body(si, li, ki)
                    b0, b1, rj = _body(sj, lj, kj)
                    v = (_interval_distance(r0, r1, r2, ni, nj, a0, a1, b0, b1) - ri - rj
                         - mi[ki] - mj[kj])
                    if count[g] > 0 and _crosses(v, thr[m], lower):
                        for c in range(count[g]):
                            stack[top], bodies[top] = child[g] + c, body
                            top += 1
                    else:
                        worst = _worse(worst, v, lower)
        out[m] = worst
    return out


@_jit
def _extreme_singular_values(A):
    """(largest, smallest) singular value of the square ``A`` (overwritten), by one-sided
    Jacobi (Hestenes: plane rotations of column pairs until every pair is orthogonal to
    rounding; the column norms are then the singular values, each to high relative
    accuracy). In place of LAPACK's gesdd of the numpy route: the same values to rounding,
    without its workspace and allocation per call."""
    n = A.shape[0]
    for _sweep in range(60):
        rotated = False
        for p in range(n - 1):
            for q in range(p + 1, n):
                alpha = 0.0
                beta = 0.0
                gamma = 0.0
                for i in range(n):
                    alpha += A[i, p] * A[i, p]
                    beta += A[i, q] * A[i, q]
                    gamma += A[i, p] * A[i, q]
                if gamma == 0.0 or abs(gamma) <= 1e-15 * math.sqrt(alpha * beta):
                    continue
                rotated = True
                zeta = (beta - alpha) / (2.0 * gamma)
                t = (1.0 if zeta >= 0.0 else -1.0) / (abs(zeta) + math.sqrt(1.0 + zeta * zeta))
                c = 1.0 / math.sqrt(1.0 + t * t)
                s = c * t
                for i in range(n):
                    ap, aq = A[i, p], A[i, q]
                    A[i, p] = c * ap - s * aq
                    A[i, q] = s * ap + c * aq
        if not rotated:
            break
    hi, lo = 0.0, math.inf
    for j in range(n):
        sq = 0.0
        for i in range(n):
            sq += A[i, j] * A[i, j]
        sv = math.sqrt(sq)
        hi = max(hi, sv)
        lo = min(lo, sv)
    return hi, lo


@_jit
def _cond_bound(g, m, per, rep, centre, dP, dR, P, R, base, plat, lc, J):
    """``MachineConstraints._cond_bound``: Weyl's bound of the condition number of the
    electric legs' homogeneous Jacobian over node ``g`` (``J`` (6, 6) scratch)."""
    k = rep[g]
    delta2 = 0.0
    for i in range(6):
        leg = per * m + i
        _, n, _, _, dn, dr = _leg_state(g, leg, rep, centre, dP, dR, P, R, base, plat)
        s0, s1, s2 = plat[leg, 0], plat[leg, 1], plat[leg, 2]
        rs0 = R[k, 0, 0] * s0 + R[k, 0, 1] * s1 + R[k, 0, 2] * s2
        rs1 = R[k, 1, 0] * s0 + R[k, 1, 1] * s1 + R[k, 1, 2] * s2
        rs2 = R[k, 2, 0] * s0 + R[k, 2, 1] * s1 + R[k, 2, 2] * s2
        J[i, 0], J[i, 1], J[i, 2] = n[0], n[1], n[2]
        J[i, 3] = (rs1 * n[2] - rs2 * n[1]) / lc[m]
        J[i, 4] = (rs2 * n[0] - rs0 * n[2]) / lc[m]
        J[i, 5] = (rs0 * n[1] - rs1 * n[0]) / lc[m]
        rho = math.sqrt(s0 * s0 + s1 * s1 + s2 * s2)
        t = rho * (dr + dn) / lc[m]
        delta2 += dn ** 2 + t ** 2
    delta = math.sqrt(delta2)
    for a in range(6):
        for b in range(6):
            if not math.isfinite(J[a, b]):
                return math.inf
    s_max, s_min = _extreme_singular_values(J)
    cond = (s_max + delta) / (s_min - delta)
    if s_min > delta and math.isfinite(cond):
        return cond
    return math.inf


@_jit
def condition_worst(thr, per, roots, stack_size, rep, centre, dP, dR, child, count, P, R, base, plat, lc):
    """(M,) the largest condition-number bound per candidate from the nodes ``roots``
    down (``MachineConstraints._condition``; an upper-bounded constraint)."""
    M = thr.shape[0]
    out = np.empty(M)
    stack = np.empty(stack_size, dtype=np.int64)
    J = np.empty((6, 6))
    for m in range(M):
        worst = -math.inf
        for r in range(roots.shape[0]):
            stack[0] = roots[r]
            top = 1
            while top > 0:
                top -= 1
                g = stack[top]
                v = _cond_bound(g, m, per, rep, centre, dP, dR, P, R, base, plat, lc, J)
                if count[g] > 0 and _crosses(v, thr[m], False):
                    top = _push(stack, top, g, child, count)
                else:
                    worst = _worse(worst, v, False)
        out[m] = worst
    return out
