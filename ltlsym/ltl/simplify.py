"""Language-preserving LTL rewriting that shrinks automata.

Works on negation normal form, bottom-up, to a fixpoint, memoised. Rules:

- constant folding and the unit/zero laws of every operator;
- ``&``/``|``: flattening, idempotence, canonical argument order (by ``str``),
  subsumption by syntactic implication (Somenzi & Bloem, CAV 2000: ``a & (a | b)
  = a``, ``a | F a = F a``, ``a & !a = false``);
- merging (``F a | F b = F (a | b)``, ``G a & G b = G (a & b)``,
  ``G F a | G F b = G F (a | b)``, ``F G a & F G b = F G (a & b)``,
  ``X a & X b = X (a & b)``, ``X a | X b = X (a | b)``,
  ``(a U c) & (b U c) = (a & b) U c``, ``(a U b) | (a U c) = a U (b | c)``,
  and the duals for ``R``, ``W``, ``M``);
- ``X a U X b = X (a U b)`` (likewise ``R W M``), ``a U (a U b) = a U b``,
  ``(a U b) U b = a U b``, ``F (a U b) = F b``, ``G (a R b) = G b``,
  ``F X a = X F a``, ``G X a = X G a`` (so ``G F X a = G F a``);
- purely eventual / purely universal formulas (Etessami & Holzmann, CONCUR
  2000; Babiak et al., TACAS 2012). ``e`` is *eventual* when ``w |= e`` implies
  ``u w |= e`` for every finite ``u``; ``u`` is *universal* when ``u w |= f``
  implies ``w |= f``. Then ``F e = e``, ``a U e = e``, ``G u = u``, ``a R u = u``,
  and ``X s = s`` when ``s`` is both (e.g. ``X G F a = G F a``).

Subformulas are simplified children first, so the recursion stays shallow at
any depth; subsumption only compares arguments that share a proposition (two
formulas over disjoint propositions imply each other only when one of them is
constant), which keeps wide conjunctions near-linear. ``limits`` (an
:class:`ltlsym.limits.Limits`) bound the time and memory spent.
"""

from __future__ import annotations

import hashlib
from functools import cache, lru_cache

from . import syntax as S
from .budget import active, checkpoint
from .nnf import negate, nnf
from .syntax import Formula

_MAX_ROUNDS = 64

_memo: dict[Formula, Formula] = {}


def simplify(f: Formula, limits=None) -> Formula:
    """An equivalent formula in NNF, usually smaller, with canonical ``&``/``|``.

    Raises :class:`~ltlsym.ltl.syntax.FormulaTooDeep` for formulas deeper than
    ``MAX_DEPTH`` and :class:`~ltlsym.errors.ResourceLimit` when ``limits``
    are reached."""
    S.check_depth(f)
    with active(limits):
        g = nnf(f)
        for h in S.subformulas(g):  # children first: every _simp call is shallow
            if h not in _memo:
                checkpoint()
                is_eventual(h), is_universal(h)
                _simp(h)
        return _simp(g)


def _simp(f: Formula) -> Formula:
    """Simplify an NNF formula bottom-up to a fixpoint (memoised)."""
    done = _memo.get(f)
    if done is not None:
        return done
    g = f
    for _ in range(_MAX_ROUNDS):
        checkpoint()
        g = _with_simplified_args(g)
        h = _rewrite(g)
        if h is g:
            break
        done = _memo.get(h)
        if done is not None:
            g = done
            break
        g = h
    _memo[f] = g
    _memo[g] = g
    return g


def _with_simplified_args(g: Formula) -> Formula:
    """``g`` with simplified children (``&``/``|`` re-flattened)."""
    if not g.args or g.op == S.NOT:
        return g
    args = tuple(_simp(a) for a in g.args)
    if g.op == S.AND:
        return S.And(*args)
    if g.op == S.OR:
        return S.Or(*args)
    return Formula(g.op, args)


# --- classes of formulas ------------------------------------------------------


@cache
def is_eventual(f: Formula) -> bool:
    """Purely eventual: closed under prepending finite words (``F`` on top, etc.)."""
    op = f.op
    if op in (S.TRUE, S.FALSE, S.FINALLY):
        return True
    if op in (S.GLOBALLY, S.NEXT):
        return is_eventual(f.args[0])
    if op in (S.AND, S.OR, S.RELEASE, S.WEAK_UNTIL, S.STRONG_RELEASE):
        return all(is_eventual(a) for a in f.args)
    if op == S.UNTIL:
        return is_eventual(f.args[1])
    return False


@cache
def is_universal(f: Formula) -> bool:
    """Purely universal: closed under taking suffixes (``G`` on top, etc.)."""
    op = f.op
    if op in (S.TRUE, S.FALSE, S.GLOBALLY):
        return True
    if op in (S.FINALLY, S.NEXT):
        return is_universal(f.args[0])
    if op in (S.AND, S.OR, S.UNTIL, S.WEAK_UNTIL, S.STRONG_RELEASE):
        return all(is_universal(a) for a in f.args)
    if op == S.RELEASE:
        return is_universal(f.args[1])
    return False


def is_eventual_and_universal(f: Formula) -> bool:
    """Both eventual and universal: its truth ignores any finite prefix."""
    return is_eventual(f) and is_universal(f)


# --- syntactic implication (Somenzi & Bloem) --------------------------------------


IMPLIES_DEPTH = 120  # deeper pairs are only compared for identity (bounded recursion)


@lru_cache(maxsize=1 << 16)
def implies(x: Formula, y: Formula) -> bool:
    """A sound, incomplete check that ``x -> y`` is valid (both in NNF)."""
    if x is y or y.op == S.TRUE or x.op == S.FALSE:
        return True
    if x.depth + y.depth > IMPLIES_DEPTH:
        return False
    xo, yo = x.op, y.op
    if xo == S.OR and all(implies(a, y) for a in x.args):
        return True
    if yo == S.AND and all(implies(x, b) for b in y.args):
        return True
    if xo == S.AND and any(implies(a, y) for a in x.args):
        return True
    if yo == S.OR and any(implies(x, b) for b in y.args):
        return True
    if xo == S.GLOBALLY and implies(x.args[0], y):  # G a -> a
        return True
    if yo == S.FINALLY and implies(x, y.args[0]):  # b -> F b
        return True
    if yo in (S.UNTIL, S.WEAK_UNTIL) and implies(x, y.args[1]):  # b -> a U b
        return True
    if yo in (S.RELEASE, S.STRONG_RELEASE) and all(implies(x, b) for b in y.args):
        return True  # a & b -> a R b
    if xo in (S.RELEASE, S.STRONG_RELEASE) and implies(x.args[1], y):
        return True  # a R b -> b
    if xo in (S.UNTIL, S.WEAK_UNTIL) and all(implies(a, y) for a in x.args):
        return True  # a U b -> a | b
    if xo == S.GLOBALLY and yo in (S.GLOBALLY, S.RELEASE, S.WEAK_UNTIL):
        target = y.args[0] if yo in (S.GLOBALLY, S.WEAK_UNTIL) else y.args[1]
        if implies(x.args[0], target):  # G a -> G b -> b R c, b W c
            return True
    if xo == yo:
        if xo in (S.NEXT, S.FINALLY, S.GLOBALLY):
            return implies(x.args[0], y.args[0])
        if xo in S.TEMPORAL_BINARY:
            return implies(x.args[0], y.args[0]) and implies(x.args[1], y.args[1])
    if xo == S.UNTIL and yo == S.WEAK_UNTIL:
        return implies(x.args[0], y.args[0]) and implies(x.args[1], y.args[1])
    if xo == S.STRONG_RELEASE and yo == S.RELEASE:
        return implies(x.args[0], y.args[0]) and implies(x.args[1], y.args[1])
    if xo == S.UNTIL and yo == S.FINALLY:
        return implies(x.args[1], y.args[0])  # a U b -> F b
    if xo == S.STRONG_RELEASE and yo == S.FINALLY:
        return implies(x.args[0], y.args[0])  # a M b -> F a
    return False


def contradicts(x: Formula, y: Formula) -> bool:
    """A sound check that ``x & y`` is unsatisfiable."""
    return implies(x, negate(y)) or implies(y, negate(x))


# --- rewriting at one node ------------------------------------------------------


KEY_CHARS = 256  # arguments are ordered by their text, cut this long


@lru_cache(maxsize=1 << 16)
def _key(f: Formula) -> tuple[str, bytes]:
    """The canonical order of ``&``/``|`` arguments: by their printed text (at
    most ``KEY_CHARS`` characters: printing a formula DAG in full can take
    exponential time), ties broken by a structural digest (the same in every
    process, unlike ``hash``)."""
    return S.to_string(f, KEY_CHARS), _digest(f)


_digests: dict[Formula, bytes] = {}


def _digest(f: Formula) -> bytes:
    """A digest of the syntax tree of ``f``, children first (any depth)."""
    stack = [f]
    while stack:
        g = stack[-1]
        if g in _digests:
            stack.pop()
            continue
        todo = [a for a in g.args if a not in _digests]
        if todo:
            stack.extend(todo)
            continue
        stack.pop()
        h = hashlib.blake2b(digest_size=12)
        h.update(f"{g.op}\0{g.name or ''}\0".encode())
        for a in g.args:
            h.update(_digests[a])
        _digests[g] = h.digest()
    return _digests[f]


def _rewrite(f: Formula) -> Formula:
    """One rewriting step at the root of ``f`` (children already simplified)."""
    op = f.op
    if op in (S.TRUE, S.FALSE, S.AP, S.NOT):
        return f
    if op in S.NARY:
        return _rewrite_nary(f)
    if op in (S.NEXT, S.FINALLY, S.GLOBALLY):
        return _rewrite_unary(f)
    return _rewrite_binary(f)


def _rewrite_unary(f: Formula) -> Formula:
    op, a = f.op, f.args[0]
    if a.op in (S.TRUE, S.FALSE):
        return a
    if op == S.NEXT:
        return a if is_eventual_and_universal(a) else f
    if op == S.FINALLY:
        if is_eventual(a):
            return a  # F e = e (also F F a = F a, F G F a = G F a)
        if a.op == S.NEXT:
            return S.X(S.F(a.args[0]))  # F X a = X F a (so G F X a = G F a)
        if a.op == S.UNTIL:
            return S.F(a.args[1])  # F (a U b) = F b
        if a.op == S.STRONG_RELEASE:
            return S.F(S.And(*a.args))  # F (a M b) = F (a & b)
        return f
    if is_universal(a):
        return a  # G u = u (also G G a = G a, G F G a = F G a)
    if a.op == S.NEXT:
        return S.X(S.G(a.args[0]))  # G X a = X G a
    if a.op == S.RELEASE:
        return S.G(a.args[1])  # G (a R b) = G b
    if a.op == S.WEAK_UNTIL:
        return S.G(S.Or(*a.args))  # G (a W b) = G (a | b)
    return f


def _rewrite_binary(f: Formula) -> Formula:
    op, (a, b) = f.op, f.args
    t, fa = S.TRUE, S.FALSE
    if a is b:
        return a  # a U a = a R a = a W a = a M a = a
    if op == S.UNTIL:
        if b.op in (t, fa) or a.op == fa:
            return b  # a U true = true, a U false = false, false U b = b
        if a.op == t:
            return S.F(b)
        if is_eventual(b) or implies(a, b):
            return b  # a U e = e
        if b.op == S.UNTIL and b.args[0] is a:
            return b  # a U (a U b) = a U b
        if a.op == S.UNTIL and a.args[1] is b:
            return a  # (a U b) U b = a U b
    elif op == S.RELEASE:
        if b.op in (t, fa) or a.op == t:
            return b  # a R true = true, a R false = false, true R b = b
        if a.op == fa:
            return S.G(b)
        if is_universal(b) or implies(b, a):
            return b  # a R u = u
        if b.op == S.RELEASE and b.args[0] is a:
            return b
        if a.op == S.RELEASE and a.args[1] is b:
            return a
    elif op == S.WEAK_UNTIL:
        if b.op == t or a.op == t:
            return S.true
        if b.op == fa:
            return S.G(a)
        if a.op == fa:
            return b
        if implies(a, b):
            return b
        if b.op == S.WEAK_UNTIL and b.args[0] is a:
            return b
        if a.op == S.WEAK_UNTIL and a.args[1] is b:
            return a
    else:  # STRONG_RELEASE: a M b = b U (a & b)
        if b.op == fa or a.op == fa:
            return S.false
        if b.op == t:
            return S.F(a)
        if a.op == t:
            return b
        if implies(b, a):
            return b
        if b.op == S.STRONG_RELEASE and b.args[0] is a:
            return b
        if a.op == S.STRONG_RELEASE and a.args[1] is b:
            return a
    if a.op == S.NEXT and b.op == S.NEXT:
        return S.X(Formula(op, (a.args[0], b.args[0])))  # X a U X b = X (a U b)
    return f


def _merge_groups(op: str, args: list[Formula]) -> list[Formula]:
    """Merge arguments of ``&`` (``op == AND``) or ``|`` that combine into one."""
    inner = S.And if op == S.AND else S.Or
    groups: dict[tuple, list[Formula]] = {}
    order: list[tuple] = []
    for g in args:
        key = _merge_key(op, g)
        if key not in groups:
            groups[key] = []
            order.append(key)
        groups[key].append(g)
    out: list[Formula] = []
    for key in order:
        members = groups[key]
        if len(members) == 1 or key[0] is None:
            out.extend(members)
        else:
            out.append(_merged(key, members, inner))
    return out


def _merge_key(op: str, g: Formula) -> tuple:
    """Grouping key of an argument of ``&``/``|``; ``(None, g)`` never merges."""
    go = g.op
    if go == S.NEXT:
        return ("X",)
    if op == S.OR:
        if go == S.FINALLY:
            return ("F",)
        if go == S.GLOBALLY and g.args[0].op == S.FINALLY:
            return ("GF",)
        if go in (S.UNTIL, S.WEAK_UNTIL):
            return (go, "left", g.args[0])  # (a U b) | (a U c) = a U (b | c)
        if go in (S.RELEASE, S.STRONG_RELEASE):
            return (go, "right", g.args[1])  # (a R c) | (b R c) = (a | b) R c
    else:
        if go == S.GLOBALLY:
            return ("G",)
        if go == S.FINALLY and g.args[0].op == S.GLOBALLY:
            return ("FG",)
        if go in (S.UNTIL, S.WEAK_UNTIL):
            return (go, "right", g.args[1])  # (a U c) & (b U c) = (a & b) U c
        if go in (S.RELEASE, S.STRONG_RELEASE):
            return (go, "left", g.args[0])  # (a R b) & (a R c) = a R (b & c)
    return (None, g)


def _merged(key: tuple, members: list[Formula], inner) -> Formula:
    tag = key[0]
    if tag == "X":
        return S.X(inner(*(g.args[0] for g in members)))
    if tag in ("F", "G"):
        build = S.F if tag == "F" else S.G
        return build(inner(*(g.args[0] for g in members)))
    if tag in ("GF", "FG"):
        outer, mid = (S.G, S.F) if tag == "GF" else (S.F, S.G)
        return outer(mid(inner(*(g.args[0].args[0] for g in members))))
    op, side, shared = key
    if side == "left":
        return Formula(op, (shared, inner(*(g.args[1] for g in members))))
    return Formula(op, (inner(*(g.args[0] for g in members)), shared))


def _rewrite_nary(f: Formula) -> Formula:
    """``&``/``|``: units, zeros, idempotence, subsumption, merging, order."""
    op = f.op
    zero, unit = (S.false, S.true) if op == S.AND else (S.true, S.false)
    build = S.And if op == S.AND else S.Or
    args: list[Formula] = []
    seen: set[Formula] = set()
    for g in f.args:  # children are simplified and so already flattened
        if g is zero:
            return zero
        if g is unit or g in seen:
            continue
        seen.add(g)
        args.append(g)
    args = _merge_groups(op, args)
    kept = _drop_subsumed(op, args)
    if kept is None:
        return zero
    args = kept
    args = sorted(set(args), key=_key)
    out = build(*args)
    return f if out is f else out


def _drop_subsumed(op: str, args: list[Formula]) -> list[Formula] | None:
    """Drop arguments implied by (``|``: implying) another; None if ``op`` is zero.

    Only pairs sharing a proposition are compared (see the module docstring),
    in the order ``(i, j)``, ``i < j``, of the argument list."""
    n = len(args)
    if n < 2:
        return args
    keep = [True] * n
    for k, (i, j) in enumerate(_candidate_pairs(args)):
        if k % 256 == 255:
            checkpoint()
        x, y = args[i], args[j]
        if op == S.AND:  # drop the weaker conjunct
            if contradicts(x, y):
                return None
            drop_i, drop_j = implies(y, x), implies(x, y)
        else:  # drop the stronger disjunct
            if implies(negate(x), y):  # !x -> y: x | y is valid
                return None
            drop_i, drop_j = implies(x, y), implies(y, x)
        if drop_j and keep[i]:
            keep[j] = False
        elif drop_i and keep[j]:
            keep[i] = False
    return [g for g, k in zip(args, keep, strict=True) if k]


def _candidate_pairs(args: list[Formula]) -> list[tuple[int, int]]:
    """Index pairs ``i < j`` of arguments with a common proposition (arguments
    without propositions pair with every other), sorted."""
    n = len(args)
    if n <= 8:
        return [(i, j) for i in range(n) for j in range(i + 1, n)]
    by_atom: dict[str, list[int]] = {}
    bare = []
    for i, g in enumerate(args):
        names = _atom_set(g)
        if not names:
            bare.append(i)
        for p in names:
            by_atom.setdefault(p, []).append(i)
    pairs: set[tuple[int, int]] = set()
    for idx in by_atom.values():
        if len(idx) > 1:
            checkpoint()
            pairs.update((a, b) for k, a in enumerate(idx) for b in idx[k + 1:])
    for i in bare:
        pairs.update((min(i, j), max(i, j)) for j in range(n) if j != i)
    return sorted(pairs)


@lru_cache(maxsize=1 << 16)
def _atom_set(f: Formula) -> frozenset[str]:
    return frozenset(S.atoms(f))
