"""Interchangeable parts of a network, which a fit cannot tell apart, put in one canonical order.

A *block* is one part of the network between its terminals (ground and the probe): the elements of one
connected component once ground and the probe are set apart (an element between ground and the probe is a
block by itself). Two blocks are interchangeable in a fit when one maps onto the other element by element
(same type, ends on the same terminals, internal nodes in correspondence; a spring or any element whose law
is odd, f(-e, -v) = -f(e, v), may be turned round) with free parameters that only they use, of the same
bounds, and equal fixed values: the two Maxwell arms of a Wiechert. Swapping the values of such blocks leaves
every prediction the same, so the optimizer's starts can end at the same optimum with the arms' labels
swapped. :func:`canonical` orders them (by relaxation time, the sum of the block's dashpot coefficients over
the sum of its stiffnesses, where it has both; else by its values), so that starts are compared, and the
result reported, in one order: arm 1 the fastest.

Blocks with custom laws are left as they are (their parameters appear inside expressions), as are blocks of
more than ``MAX_BLOCK_ELEMENTS`` elements (the matching is a search over element assignments).
"""
from __future__ import annotations

import functools

import numpy as np

MAX_BLOCK_ELEMENTS = 8


@functools.lru_cache(maxsize=None)
def _odd(kind_cls) -> bool:
    """Whether the law of an element type is odd in (e, v): the element may be turned round."""
    import sympy as sp
    kind = kind_cls()
    e, v = sp.Symbol("e", real=True), sp.Symbol("v", real=True)
    p = {name: sp.Symbol(name, positive=True) for name in kind.params}
    try:
        return sp.simplify(kind.law(-e, -v, p) + kind.law(e, v, p)) == 0
    except Exception:  # noqa: BLE001 - a law sympy cannot compare: keep its orientation
        return False


def _blocks(net):
    """The elements of each block, in the network's order (blocks in order of their first element)."""
    from ..network.graph import GROUND
    terminals = {GROUND, net.probe}
    parent = {}

    def find(n):
        while parent.setdefault(n, n) != n:
            parent[n] = parent[parent[n]]
            n = parent[n]
        return n

    for el in net.elements:
        inner = [n for n in el.nodes() if n not in terminals]
        for n in inner:
            find(n)
        if len(inner) == 2:
            parent[find(inner[0])] = find(inner[1])
    blocks = {}
    for el in net.elements:
        inner = [n for n in el.nodes() if n not in terminals]
        key = ("node", find(inner[0])) if inner else ("element", el.index)
        blocks.setdefault(key, []).append(el)
    return list(blocks.values()), terminals


def _slots(block):
    """(element, parameter, name or None, value) of every parameter of a block's elements."""
    return [(el, p, el.refs.get(p), el.values.get(p)) for el in block for p in el.kind.params]


def _match(a, b, terminals, free):
    """The map of parameter names from block ``a`` onto block ``b`` if one is the other with its parameters
    renamed (free ones to free ones of the same bounds, fixed ones to equal values), else None."""
    if len(a) != len(b) or sorted(el.type for el in a) != sorted(el.type for el in b):
        return None

    def search(i, used, nodes, names):
        if i == len(a):
            return names
        ea = a[i]
        for j, eb in enumerate(b):
            if j in used or eb.type != ea.type:
                continue
            ends = [(eb.a, eb.b)] + ([(eb.b, eb.a)] if _odd(type(ea.kind)) else [])
            for ta, tb in ends:
                n2, ok = dict(nodes), True
                for x, y in ((ea.a, ta), (ea.b, tb)):
                    if (x in terminals or y in terminals) and x != y:
                        ok = False
                    elif n2.setdefault(x, y) != y or any(v == y and k != x for k, v in n2.items()):
                        ok = False
                if not ok:
                    continue
                m2 = dict(names)
                for p in ea.kind.params:
                    ra, rb = ea.refs.get(p), eb.refs.get(p)
                    fa, fb = ra in free, rb in free
                    if fa != fb:
                        ok = False
                    elif fa:
                        A, B = free[ra], free[rb]
                        if (A.lower, A.upper, A.log) != (B.lower, B.upper, B.log) or m2.setdefault(ra, rb) != rb \
                                or any(v == rb and k != ra for k, v in m2.items()):
                            ok = False
                    elif ea.values.get(p) != eb.values.get(p):
                        ok = False
                    if not ok:
                        break
                if ok:
                    found = search(i + 1, used | {j}, n2, m2)
                    if found is not None:
                        return found
        return None

    return search(0, frozenset(), {t: t for t in terminals}, {})


def interchangeable(spec) -> list:
    """Classes of interchangeable blocks of a fit: each class a list of blocks (at least two), each block the
    list of its free parameter names, corresponding in order across the class."""
    if spec.model.is_static:
        return []
    from ..network.elements import Custom
    from .spec import _build
    net = _build(spec.model)
    free = {f.name: f for f in spec.free}
    blocks, terminals = _blocks(net)
    users = {}
    for k, block in enumerate(blocks):
        for _, _, ref, _ in _slots(block):
            if ref is not None:
                users.setdefault(ref, set()).add(k)
    candidates = []
    for k, block in enumerate(blocks):
        refs = [ref for _, _, ref, _ in _slots(block) if ref in free]
        if (refs and len(block) <= MAX_BLOCK_ELEMENTS and not any(isinstance(el.kind, Custom) for el in block)
                and all(users[ref] == {k} for ref in refs)):
            candidates.append(block)
    classes, taken = [], set()
    for i, first in enumerate(candidates):
        if i in taken:
            continue
        names = list(dict.fromkeys(ref for _, _, ref, _ in _slots(first) if ref in free))
        members = [names]
        for j in range(i + 1, len(candidates)):
            if j in taken:
                continue
            m = _match(first, candidates[j], terminals, free)
            if m is not None:
                members.append([m[n] for n in names])
                taken.add(j)
        if len(members) > 1:
            classes.append(members)
    return classes


def canonical(classes, free, x):
    """``x`` (fit coordinates, in the order of ``free``) with the values of each class's blocks reordered so
    that block 1 has the shortest relaxation time (or the smallest values), and the permutation applied
    (``x_new = x[perm]``)."""
    index = {f.name: i for i, f in enumerate(free)}
    perm = np.arange(len(free))
    for members in classes:
        cols = [[index[n] for n in names] for names in members]

        def key(c):
            values = [free[i].from_x(float(x[i])) for i in c]
            k = sum(v for i, v in zip(c, values) if free[i].unit == "N/m")
            eta = sum(v for i, v in zip(c, values) if free[i].unit == "N*s/m")
            return ((eta / k,) if k > 0 and eta > 0 else ()) + tuple(values)

        order = sorted(range(len(cols)), key=lambda m: key(cols[m]))
        for target, source in zip(cols, (cols[m] for m in order)):
            perm[target] = source
    return np.asarray(x)[perm], perm
