"""Table search shared by the loop (:mod:`pipeline.sim.kernel`) and the WHR unit (:mod:`pipeline.sim.whr_step`).

It sits in a module of its own so that :mod:`pipeline.sim.components`, which dispatches to the WHR unit, and
the kernel, which calls the components, import it without an import cycle.  Imports only
:mod:`pipeline.sim.jit` (``setup.py`` compiles it with the loop).
"""
from __future__ import annotations

from .jit import jit, jit_inline


@jit
def bracket(row, n, x):
    """Index ``i`` and fraction ``f`` of ``x`` in the sorted first ``n`` entries of ``row`` (clamped)."""
    if n < 2 or x <= row[0]:
        return 0, 0.0
    if x >= row[n - 1]:
        return n - 2, 1.0
    lo = 0
    hi = n - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if row[mid] <= x:
            lo = mid
        else:
            hi = mid
    return lo, (x - row[lo]) / (row[hi] - row[lo])


@jit_inline
def bracket_at(tab, o, n, x):
    """:func:`bracket` on the sorted ``n`` entries ``tab[o:o+n]`` of the flat array ``tab`` (clamped)."""
    if n < 2 or x <= tab[o]:
        return 0, 0.0
    if x >= tab[o + n - 1]:
        return n - 2, 1.0
    lo = 0
    hi = n - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if tab[o + mid] <= x:
            lo = mid
        else:
            hi = mid
    return lo, (x - tab[o + lo]) / (tab[o + hi] - tab[o + lo])
