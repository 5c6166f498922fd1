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
  the candidate's threshold (``_crosses``: the limit, or the branch and bound's value)
  AND could still be worse than the worst value found so far (``_improves``) is
  replaced by its sub-blocks, depth first, down to single samples, where the bound is the
  value itself; the root items are visited worst bound first and a node's sub-blocks
  worst first, so that the worst value is found early. The worst bound over the leaves
  is what the numpy route's recursive replacement gives (a min of mins, or a max of
  maxes), NaN propagating as in numpy: where the worst sample crosses the threshold it
  is reached (every block holding it has a bound at least as bad) and it is the result;
  otherwise the running worst never crosses the threshold, the second test never
  prunes and the refinement is the numpy route's;
- one walk (:func:`block_worst`) for the stroke, the joint angles and the condition
  number, a small integer switch choosing the bound; :func:`clearance_worst` for the
  leg pairs (an axis screen at the roots, then each body pair);
- the bound helpers are inlined (numba's IR) or compiled without numba's runtime: a
  call of a runtime function pays two atomic reference-count updates per array
  argument, more than a node's bound costs.

No fastmath: every expression is the numpy route's, in its order, so the values agree to
rounding (the tests: 1e-12 relative, the same verdicts). ``nogil``: a caller may run
batches in threads.
"""

from __future__ import annotations

import math

import numba
import numpy as np

__all__ = ["block_worst", "clearance_worst", "STROKE", "UJOINT", "SPHERICAL", "CONDITION"]

STROKE, UJOINT, SPHERICAL, CONDITION = 0, 1, 2, 3
"""The constraints of :func:`block_worst`: a leg's stroke, its universal- and spherical-joint
angles, the condition number of a candidate's electric legs."""

_jit = numba.njit(cache=True, error_model="numpy", nogil=True)
# the helpers: inlined (numba's IR), or without numba's runtime: a call of an NRT function
# pays two atomic reference-count updates per array argument, more than a node's bound costs
_inline = numba.njit(cache=True, error_model="numpy", nogil=True, inline="always")
_bare = numba.njit(cache=True, error_model="numpy", nogil=True, _nrt=False)


@_inline
def _nmin(a, b):
    """``np.minimum``: NaN if either is."""
    if a != a or b != b:
        return math.nan
    return a if a < b else b


@_inline
def _nmax(a, b):
    """``np.maximum``: NaN if either is."""
    if a != a or b != b:
        return math.nan
    return a if a > b else b


@_inline
def _worse(worst, v, lower):
    """The worse of the running ``worst`` and ``v`` (lower bound: the smaller; NaN sticks)."""
    if worst != worst or v != v:
        return math.nan
    if lower:
        return v if v < worst else worst
    return v if v > worst else worst


@_inline
def _crosses(v, limit, lower):
    """``_BlockBounds._crosses``: whether the bound ``v`` could cross ``limit``."""
    tol = 1e-9 * max(1.0, abs(limit))
    return v < limit + tol if lower else v > limit - tol


@_inline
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


@_inline
def _angle(a0, a1, a2, b):
    """``feasibility.angle_between``: atan2(|a x b|, a . b)."""
    cx = a1 * b[2] - a2 * b[1]
    cy = a2 * b[0] - a0 * b[2]
    cz = a0 * b[1] - a1 * b[0]
    return math.atan2(math.sqrt(cx * cx + cy * cy + cz * cz), a0 * b[0] + a1 * b[1] + a2 * b[2])


@_inline
def _leg_bound(kind, g, leg, rep, centre, dP, dR, P, R, base, plat, lmin, lmax, home):
    """``_BlockBounds._leg_bound`` of a stroke or joint-angle constraint."""
    length, n, nt, ds, dn, dr = _leg_state(g, leg, rep, centre, dP, dR, P, R, base, plat)
    if kind == STROKE:
        return _nmin(length - lmin[leg], lmax[leg] - length) - ds
    if kind == UJOINT:
        return _angle(home[leg, 0], home[leg, 1], home[leg, 2], n) + dn
    growth = 2.0 * math.asin(_nmin(1.0, 0.5 * dr))
    return _angle(home[leg, 0], home[leg, 1], home[leg, 2], nt) + dn + growth


@_inline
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


@_inline
def _moves(shape, length, ds, dn):
    """``constraints._moves``: the (tube, rod) displacement bounds of a leg over a block."""
    rod = ds if shape[3] <= 2.0 * (length - ds) else ds + shape[3] * dn
    return shape[1] * dn, rod


@_inline
def _body(shape, length, k):
    """Body ``k`` (0 tube, 1 rod) of a leg: its interval on the axis and its radius."""
    if k == 0:
        return 0.0, shape[1], shape[0]
    return length - shape[3], length, shape[2]


@_bare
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


@_bare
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


@_inline
def _improves(v, worst, lower):
    """Whether a block with bound ``v`` could still make the running ``worst`` worse (a
    bound is attained no better than it: lower bound v < worst, upper v > worst)."""
    return v < worst if lower else v > worst


@_inline
def _refines(g, v, limit, lower, worst, count):
    """Whether node ``g`` with bound ``v`` is replaced by its sub-blocks: it has some, its
    bound could cross the threshold and could still change the worst found so far."""
    return count[g] > 0 and _crosses(v, limit, lower) and _improves(v, worst, lower)


@_inline
def _insert(stack, values, bottom, top, g, v, lower):
    """Push node ``g`` with bound ``v`` onto ``stack[bottom:top]`` kept ordered so that
    the worst bound is on top (popped first): the new top."""
    i = top
    while i > bottom and (values[i - 1] < v if lower else values[i - 1] > v):
        stack[i], values[i] = stack[i - 1], values[i - 1]
        i -= 1
    stack[i], values[i] = g, v
    return top + 1


@_inline
def _root_order(bounds, limit, lower, crossing):
    """(worst, items): the worst of the root items' ``bounds`` that cannot cross ``limit``
    (leaves whatever else is found; NaN sticks), and the indices of the others, worst
    bound first (``crossing``: scratch of the bounds' size)."""
    worst = math.inf if lower else -math.inf
    k = 0
    for item in range(bounds.shape[0]):
        if _crosses(bounds[item], limit, lower):
            crossing[k] = item
            k += 1
        else:
            worst = _worse(worst, bounds[item], lower)
    items = crossing[:k]
    order = np.argsort(bounds[items]) if lower else np.argsort(-bounds[items])
    return worst, items[order]


@_jit
def block_worst(kind, lower, thr, slots, per, roots, stack_size, rep, centre, dP, dR, child, count, P, R,
                base, plat, lmin, lmax, home, lc):
    """(M,) the worst bound per candidate of constraint ``kind`` over its items, from the
    nodes ``roots`` down: the designed legs ``slots`` of each candidate (flat leg ``per m
    + slot``) of a per-leg constraint (``_BlockBounds._per_leg``), or the candidate's
    electric legs at once (:data:`CONDITION`, ``slots`` one entry, an upper-bounded
    constraint: ``MachineConstraints._condition``).

    A branch and bound over the numpy route's refinement: a node is refined only where
    its bound could cross the threshold (as the numpy route) AND could still be worse
    than the worst value found so far; the root items are visited worst bound first,
    each node's sub-blocks worst first. The result is the numpy route's: where the worst
    sample value crosses the threshold every sample worse than the running worst is
    reached (its blocks' bounds are at least as bad), so it is that sample's value; else
    the running worst never crosses it and the refinement is the numpy route's."""
    M = thr.shape[0]
    S = slots.shape[0]
    n_items = roots.shape[0] * S
    out = np.empty(M)
    stack = np.empty(stack_size, dtype=np.int64)
    values = np.empty(stack_size)
    bounds = np.empty(n_items)
    J = np.empty((6, 6))
    crossing = np.empty(n_items, dtype=np.int64)
    for m in range(M):
        for r in range(roots.shape[0]):
            for s in range(S):
                bounds[r * S + s] = (_cond_bound(roots[r], m, per, rep, centre, dP, dR, P, R, base, plat, lc, J) if kind == CONDITION
                                    else _leg_bound(kind, roots[r], per * m + slots[s], rep, centre, dP, dR, P, R, base, plat,
                                                    lmin, lmax, home))
        worst, items = _root_order(bounds, thr[m], lower, crossing)
        for item in items:
            leg = per * m + slots[item % S]
            stack[0], values[0] = roots[item // S], bounds[item]
            top = 1
            while top > 0:
                top -= 1
                g, v = stack[top], values[top]
                if _refines(g, v, thr[m], lower, worst, count):
                    bottom = top
                    for c in range(count[g]):
                        cg = child[g] + c
                        v = (_cond_bound(cg, m, per, rep, centre, dP, dR, P, R, base, plat, lc, J) if kind == CONDITION
                             else _leg_bound(kind, cg, leg, rep, centre, dP, dR, P, R, base, plat, lmin, lmax, home))
                        top = _insert(stack, values, bottom, top, cg, v, lower)
                else:
                    worst = _worse(worst, v, lower)
        out[m] = worst
    return out


@_inline
def _pair_bound(g, i, j, body, r0, r1, r2, si, sj, rep, centre, dP, dR, P, R, base, plat):
    """``_BlockBounds._pair_bound``: the bound over node ``g`` of the clearance of body pair
    ``body`` (``2 k_i + k_j``, k = 0 tube, 1 rod) of flat legs ``i``, ``j``."""
    li, ni, _, dsi, dni, _ = _leg_state(g, i, rep, centre, dP, dR, P, R, base, plat)
    lj, nj, _, dsj, dnj, _ = _leg_state(g, j, rep, centre, dP, dR, P, R, base, plat)
    return _body_bound(body, r0, r1, r2, si, sj, li, ni, dsi, dni, lj, nj, dsj, dnj)


@_inline
def _body_bound(body, r0, r1, r2, si, sj, li, ni, dsi, dni, lj, nj, dsj, dnj):
    """The body pair's surface distance at the legs' states minus both bodies' displacement bounds."""
    ki, kj = body // 2, body % 2
    mi, mj = _moves(si, li, dsi, dni), _moves(sj, lj, dsj, dnj)
    a0, a1, ri = _body(si, li, ki)
    b0, b1, rj = _body(sj, lj, kj)
    return _interval_distance(r0, r1, r2, ni, nj, a0, a1, b0, b1) - ri - rj - mi[ki] - mj[kj]


@_jit
def clearance_worst(lower, screen, thr, first, second, per, roots, stack_size, cached, rep, centre, dP, dR, child,
                    count, P, R, base, plat, shapes):
    """(M,) the smallest clearance bound per candidate over the leg pairs ``first[q]``,
    ``second[q]`` (slots) of each, from the nodes ``roots`` down (``_BlockBounds._clearance``):
    at a root the two legs' whole axes (``screen``; else the four body pairs at once: the
    exact values at single samples), where that could cross the four body pairs, and
    each body pair that could cross refined on its own. The same branch and bound as
    :func:`block_worst` (an item refined only while it could still be worse than the
    smallest clearance found so far; the root items smallest axis bound first, a node's
    sub-blocks smallest first): the numpy route's result."""
    M = thr.shape[0]
    Q, n_roots = first.shape[0], roots.shape[0]
    out = np.empty(M)
    stack = np.empty(stack_size, dtype=np.int64)
    bodies = np.empty(stack_size, dtype=np.int64)
    values = np.empty(stack_size)
    axes = np.empty(n_roots * Q)
    # the legs at the roots, once per candidate for all pairs: length, n, ds, dn per (root, slot)
    st_l = np.empty((n_roots, per))
    st_n = np.empty((n_roots, per, 3))
    st_ds = np.empty((n_roots, per))
    st_dn = np.empty((n_roots, per))
    stamp = np.full((cached, per), -1, dtype=np.int64)  # the candidate whose state is kept
    kept = np.empty((cached, per, 6))  # length, n, ds, dn
    crossing = np.empty(n_roots * Q, dtype=np.int64)
    for m in range(M):
        for r in range(n_roots):
            for slot in range(per):
                length, n, _, ds, dn, _ = _leg_state(roots[r], per * m + slot, rep, centre, dP, dR, P, R, base, plat)
                st_l[r, slot], st_ds[r, slot], st_dn[r, slot] = length, ds, dn
                st_n[r, slot, 0], st_n[r, slot, 1], st_n[r, slot, 2] = n[0], n[1], n[2]
            for q in range(Q):
                a, b = first[q], second[q]
                i, j = per * m + a, per * m + b
                si, sj = shapes[i], shapes[j]
                li, lj = st_l[r, a], st_l[r, b]
                ni = (st_n[r, a, 0], st_n[r, a, 1], st_n[r, a, 2])
                nj = (st_n[r, b, 0], st_n[r, b, 1], st_n[r, b, 2])
                mi, mj = _moves(si, li, st_ds[r, a], st_dn[r, a]), _moves(sj, lj, st_ds[r, b], st_dn[r, b])
                axis = _interval_distance(base[i, 0] - base[j, 0], base[i, 1] - base[j, 1], base[i, 2] - base[j, 2],
                                          ni, nj, _nmin(0.0, li - si[3]), _nmax(li, si[1]),
                                          _nmin(0.0, lj - sj[3]), _nmax(lj, sj[1]))
                axes[r * Q + q] = (axis - _nmax(si[0], si[2]) - _nmax(sj[0], sj[2]) - _nmax(mi[0], mi[1])
                                   - _nmax(mj[0], mj[1]))
        if screen:  # the axis screen: an item that cannot cross is a leaf
            worst, items = _root_order(axes, thr[m], lower, crossing)
        else:
            worst, items = math.inf, np.arange(n_roots * Q)
        for item in items:
            r, q = item // Q, item % Q
            v = axes[item]
            if screen and not (_crosses(v, thr[m], lower) and _improves(v, worst, lower)):
                worst = _worse(worst, v, lower)
                continue
            a, b = first[q], second[q]
            i, j = per * m + a, per * m + b
            si, sj = shapes[i], shapes[j]
            r0, r1, r2 = base[i, 0] - base[j, 0], base[i, 1] - base[j, 1], base[i, 2] - base[j, 2]
            g0 = roots[r]
            ni = (st_n[r, a, 0], st_n[r, a, 1], st_n[r, a, 2])
            nj = (st_n[r, b, 0], st_n[r, b, 1], st_n[r, b, 2])
            top = 0
            for body in range(4):  # the four body pairs at the root
                bv = _body_bound(body, r0, r1, r2, si, sj, st_l[r, a], ni, st_ds[r, a], st_dn[r, a],
                                 st_l[r, b], nj, st_ds[r, b], st_dn[r, b])
                top = _insert_pair(stack, bodies, values, 0, top, g0, body, bv, lower)
            while top > 0:
                top -= 1
                g, body, v = stack[top], bodies[top], values[top]
                if _refines(g, v, thr[m], lower, worst, count):
                    bottom = top
                    for c in range(count[g]):
                        cg = child[g] + c
                        if cg < cached:
                            for slot in (a, b):
                                if stamp[cg, slot] != m:
                                    ls, ns, _, dss, dns, _ = _leg_state(cg, per * m + slot, rep, centre, dP, dR, P, R,
                                                                        base, plat)
                                    kept[cg, slot, 0], kept[cg, slot, 4], kept[cg, slot, 5] = ls, dss, dns
                                    kept[cg, slot, 1], kept[cg, slot, 2], kept[cg, slot, 3] = ns[0], ns[1], ns[2]
                                    stamp[cg, slot] = m
                            bv = _body_bound(body, r0, r1, r2, si, sj, kept[cg, a, 0],
                                             (kept[cg, a, 1], kept[cg, a, 2], kept[cg, a, 3]), kept[cg, a, 4],
                                             kept[cg, a, 5], kept[cg, b, 0],
                                             (kept[cg, b, 1], kept[cg, b, 2], kept[cg, b, 3]), kept[cg, b, 4],
                                             kept[cg, b, 5])
                        else:
                            bv = _pair_bound(cg, i, j, body, r0, r1, r2, si, sj, rep, centre, dP, dR, P, R, base, plat)
                        top = _insert_pair(stack, bodies, values, bottom, top, cg, body, bv, lower)
                else:
                    worst = _worse(worst, v, lower)
        out[m] = worst
    return out


@_inline
def _insert_pair(stack, bodies, values, bottom, top, g, body, v, lower):
    """:func:`_insert` of node ``g``'s body pair ``body``."""
    i = top
    while i > bottom and (values[i - 1] < v if lower else values[i - 1] > v):
        stack[i], bodies[i], values[i] = stack[i - 1], bodies[i - 1], values[i - 1]
        i -= 1
    stack[i], bodies[i], values[i] = g, body, v
    return top + 1
