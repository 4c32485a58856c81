"""The scaling family as NuSMV models, to compare ltlsym with a BDD model checker.

:func:`to_smv` writes a ``Problem`` as one SMV module: a variable per robot over
its region indices (``0..n-1`` in ``WTS.regions`` order), ``INIT`` the start,
``TRANS`` the robot's moves, the collision rules as ``INVAR`` (vertex) and
``TRANS`` (swap), and ``LTLSPEC !(phi)``. A counterexample to that spec is a
run satisfying ``phi``, so NuSMV's ``is false`` means a plan exists; NuSMV
decides existence only (no costs). :func:`run_nusmv` runs the binary with a
time budget and measures its CPU time. ``benchmarks/engines.py --nusmv PATH``
runs both side by side with ltlsym's engines.
"""

from __future__ import annotations

import os
import re
import resource
import subprocess
import tempfile
import time
from pathlib import Path

_LTL = {"!": "!", "X": "X", "F": "F", "G": "G", "&": "&", "|": "|",
        "->": "->", "<->": "<->", "U": "U", "R": "V"}


# -- model ------------------------------------------------------------------------

def _var(problem, robot) -> str:
    """The SMV variable of ``robot``: ``q<k>`` for its slot ``k``."""
    return f"q{problem.robots.index(robot)}"


def _among(var: str, indices) -> str:
    """``var`` takes one of ``indices``; ``FALSE`` for none."""
    ks = sorted(set(indices))
    if not ks:
        return "FALSE"
    if len(ks) == 1:
        return f"{var} = {ks[0]}"
    return f"{var} in {{{', '.join(map(str, ks))}}}"


def _atom(problem, name: str) -> str:
    """The state predicate of the proposition ``robot@place``."""
    robot, _, place = name.partition("@")
    if robot not in problem.robots:
        return "FALSE"
    wts = problem.wts[robot]
    return _among(_var(problem, robot), (wts.index[q] for q in wts.regions_of(place)))


def _ltl(problem, f) -> str:
    """``f`` in NuSMV's LTL syntax, fully parenthesised (``W``, ``M`` rewritten:
    ``a W b = a U (b | G a)``, ``a M b = b U (a & b)``)."""
    if f.op in ("true", "false"):
        return f.op.upper()
    if f.op == "ap":
        return f"({_atom(problem, str(f.name))})"
    args = [_ltl(problem, a) for a in f.args]
    if f.op == "W":
        return f"({args[0]} U ({args[1]} | G {args[0]}))"
    if f.op == "M":
        return f"({args[1]} U ({args[0]} & {args[1]}))"
    if len(args) == 1:
        return f"({_LTL[f.op]} {args[0]})"
    return "(" + f" {_LTL[f.op]} ".join(args) + ")"


def _moves(problem, robot) -> str:
    """``TRANS`` of one robot: a case over its regions; no move is ``FALSE``."""
    wts, var = problem.wts[robot], _var(problem, robot)
    rows = [f"    {var} = {k} : "
            + _among(f"next({var})", (wts.index[d] for d, _ in wts.post(q))) + ";"
            for k, q in enumerate(wts.regions)]
    return "TRANS\n  case\n" + "\n".join(rows) + "\n    TRUE : FALSE;\n  esac"


def _same(problem, i, j, x: str, y: str) -> str:
    """``x`` (a region index of ``i``) and ``y`` (of ``j``) name one region."""
    wi, wj = problem.wts[i], problem.wts[j]
    if wi.regions == wj.regions:
        return f"({x} = {y})"
    pairs = [f"({x} = {wi.index[q]} & {y} = {wj.index[q]})"
             for q in wi.regions if q in wj.index]
    return "(" + " | ".join(pairs) + ")" if pairs else "FALSE"


def _rule(problem, rule, i, j) -> list[str]:
    """The vertex ``INVAR`` and the swap ``TRANS`` of ``rule`` for ``i``, ``j``."""
    vi, vj = _var(problem, i), _var(problem, j)
    ei = _among(vi, (problem.wts[i].index[q] for q in rule.exempt
                     if q in problem.wts[i].index))
    ej = _among(vj, (problem.wts[j].index[q] for q in rule.exempt
                     if q in problem.wts[j].index))
    out = []
    if rule.vertex:
        out.append(f"INVAR !({_same(problem, i, j, vi, vj)} & !({ei}))")
    if rule.swap:
        out.append(f"TRANS !(!{_same(problem, i, j, vi, vj)}"
                   f" & {_same(problem, i, j, f'next({vi})', vj)}"
                   f" & {_same(problem, i, j, vi, f'next({vj})')}"
                   f" & !(({ei}) & ({ej})))")
    return out


def _collisions(problem) -> list[str]:
    """Every rule of ``problem.collisions`` for every pair of its robots."""
    out = []
    for rule in problem.collisions:
        for k, i in enumerate(rule.robots):
            for j in rule.robots[k + 1:]:
                out += _rule(problem, rule, i, j)
    return out


def to_smv(problem) -> str:
    """An SMV model of ``problem`` whose one ``LTLSPEC`` is ``!(phi)``."""
    lines = ["MODULE main", "VAR"]
    for r in problem.robots:
        lines.append(f"  {_var(problem, r)} : 0..{len(problem.wts[r]) - 1};"
                     f"  -- robot {r}")
    start = " & ".join(f"{_var(problem, r)} = {w.index[w.initial]}"
                       for r in problem.robots for w in [problem.wts[r]])
    lines += [f"INIT {start}"] + [_moves(problem, r) for r in problem.robots]
    lines += _collisions(problem)
    lines.append(f"LTLSPEC !{_ltl(problem, problem.formula)}")
    return "\n".join(lines) + "\n"


# -- running ----------------------------------------------------------------------

_VERDICT = re.compile(r"^-- specification .* is (true|false)\s*$", re.M)


def _child_cpu() -> float:
    """User plus system CPU seconds of this process's finished children."""
    u = resource.getrusage(resource.RUSAGE_CHILDREN)
    return u.ru_utime + u.ru_stime


def run_nusmv(binary, smv_text: str, budget_s: float, dcx: bool = False) -> dict:
    """Check ``smv_text`` with ``binary -dynamic [-dcx]``, killed after
    ``budget_s``; ``satisfiable`` is true when the spec ``!(phi)`` is false."""
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "model.smv")
        Path(path).write_text(smv_text)
        cmd = [str(binary), "-dynamic"] + (["-dcx"] if dcx else []) + [path]
        cpu0, t0 = _child_cpu(), time.perf_counter()
        proc = subprocess.Popen(cmd, stdout=subprocess.PIPE,
                                stderr=subprocess.STDOUT, text=True)
        try:
            out, _ = proc.communicate(timeout=budget_s)
        except subprocess.TimeoutExpired:
            proc.kill()
            out = None
            proc.communicate()
        wall, cpu = time.perf_counter() - t0, _child_cpu() - cpu0
    found = _VERDICT.findall(out or "")
    if out is None:
        status = "timeout"
    else:
        status = "ok" if proc.returncode == 0 and len(found) == 1 else "error"
    sat = found[0] == "false" if status == "ok" else None
    return {"status": status, "cpu_s": cpu, "wall_s": wall, "satisfiable": sat}
