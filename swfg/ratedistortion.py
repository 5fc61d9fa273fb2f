"""Rate-distortion of wireframes (DESIGN.md §7.1, issue #13): error against wireframe size along
a method's sweep, and the error at a common length budget.

Every wireframe vertex is pinned by the reconstruction, so a denser wireframe can only lower the
Hausdorff distance; comparing methods at their default operating points rewards density. Each
method is therefore swept along its one size/fidelity parameter, and its error is read off its
own sweep at a length budget common to all methods:

- :func:`lower_envelope`: the points no shorter point beats (running minimum of the error in
  order of length), i.e. the best error the method reached with at most that much length;
- :func:`at_budget`: the envelope at one length, linear in log-log between envelope points, flat
  after the last one, ``None`` outside the swept lengths (no extrapolation);
- :func:`target`, :func:`budget`: the per-model budget rule.
"""
from __future__ import annotations

import math
import statistics

import numpy as np


FLOOR = 1e-12
"""Errors below this (an exact reconstruction, e.g. a box from its 12 edges) count as this on
the log scale, so that the best possible point is not dropped."""


def _points(length, error):
    """Finite (length > 0, error >= 0) pairs sorted by length (then error), errors floored at
    :data:`FLOOR`."""
    L = np.asarray(length, dtype=float).ravel()
    E = np.asarray(error, dtype=float).ravel()
    ok = np.isfinite(L) & np.isfinite(E) & (L > 0) & (E >= 0)
    E = np.maximum(E, FLOOR)
    order = np.lexsort((E[ok], L[ok]))
    return L[ok][order], E[ok][order]


def lower_envelope(length, error):
    """The monotone lower envelope of a sweep: the points whose error is below that of every
    shorter point.

    Parameters
    ----------
    length, error : sequences of the same size; pairs with a missing or non-finite value, a
        length <= 0 or a negative error are ignored (a failed or N.A. point has none)

    Returns
    -------
    (L, E) : float arrays, L strictly increasing and E strictly decreasing.
    """
    L, E = _points(length, error)
    keep = []
    best = math.inf
    for i, e in enumerate(E):
        if e < best and (not keep or L[i] > L[keep[-1]]):
            keep.append(i)
            best = e
    return L[keep], E[keep]


def at_budget(length, error, budget):
    """The error of a sweep at wireframe length ``budget``, read off its :func:`lower_envelope`.

    Between two envelope points the error is interpolated linearly in log(length)-log(error);
    beyond the last envelope point (longer points exist but are no better) it stays at that
    point's error; at or beyond the sweep's shortest and longest lengths it is the point itself,
    and outside them ``None``: extrapolating a sweep is a guess, not a measurement.

    Returns
    -------
    float or None
    """
    if budget is None or not np.isfinite(budget) or budget <= 0:
        return None
    L_all, _ = _points(length, error)
    if not len(L_all) or budget < L_all[0] or budget > L_all[-1]:
        return None
    L, E = lower_envelope(length, error)
    if budget >= L[-1]:
        return float(E[-1])
    return float(np.exp(np.interp(np.log(budget), np.log(L), np.log(E))))


def target(gt_sharp_length, default_lengths):
    """The length a model's budget aims at, and the rule that gave it: the total length of the
    CAD model's sharp B-rep curves where ground truth has some (the wireframe a CAD designer
    would draw first), else the median of the methods' default wireframe lengths.

    Returns
    -------
    (length or None, rule) with rule ``"sharp B-rep length"``, ``"median default length"`` or
    ``"none"``.
    """
    if gt_sharp_length is not None and np.isfinite(gt_sharp_length) and gt_sharp_length > 0:
        return float(gt_sharp_length), "sharp B-rep length"
    lengths = [float(x) for x in default_lengths
               if x is not None and np.isfinite(x) and x > 0]
    if lengths:
        return float(statistics.median(lengths)), "median default length"
    return None, "none"


def budget(gt_sharp_length, default_lengths, ranges=()):
    """The common wireframe-length budget of one model: the :func:`target` where as many
    methods' sweeps cover it as cover any length, else the nearest length (in log) that the most
    sweeps cover — the nearest end of the range all sweeps share when there is one — so that as
    many methods as possible are read off their own measurements rather than N.A.

    Parameters
    ----------
    gt_sharp_length, default_lengths : see :func:`target`
    ranges : (shortest, longest) swept length of each method with points

    Returns
    -------
    (budget or None, target or None, rule): rule is :func:`target`'s, plus ``", moved to the
    nearest length k of m sweeps cover"`` when the budget is not the target.
    """
    goal, rule = target(gt_sharp_length, default_lengths)
    ranges = [r for r in ranges if r is not None]
    if goal is None or not ranges:
        return goal, goal, rule

    def cover(x):
        return sum(lo <= x <= hi for lo, hi in ranges)

    # the most-covered lengths form intervals whose ends are range ends: the nearest one to the
    # target is the target itself or one of those ends
    candidates = [goal] + [x for r in ranges for x in r]
    best = max(cover(x) for x in candidates)
    b = min((x for x in candidates if cover(x) == best), key=lambda x: (abs(math.log(x / goal)), x))
    if b == goal:
        return goal, goal, rule
    return b, goal, f"{rule}, moved to the nearest length {best} of {len(ranges)} sweeps cover"


def swept_range(length, error):
    """(shortest, longest) length of a sweep's usable points, None when it has none."""
    L, _ = _points(length, error)
    return (float(L[0]), float(L[-1])) if len(L) else None


def geometric_mean(values):
    """Geometric mean of positive values (None when there are none)."""
    v = [float(x) for x in values if x is not None and np.isfinite(x) and x > 0]
    return float(np.exp(np.mean(np.log(v)))) if v else None
