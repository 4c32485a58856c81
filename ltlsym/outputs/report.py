"""Text rendering of plans and automata statistics for ``ltlsym plan`` and
``ltlsym translate`` (``ltlsym check`` tables come from :mod:`ltlsym.running.batch`), so
that ``ltlsym.running.cli`` stays argument parsing and exit codes.
"""

from __future__ import annotations

from ..plan import Result

EXACT = 2**53
"""Floats below this that are whole numbers print as the integer they are;
beyond, a float's digits past the 16th are noise (``1e30`` is not
``1000000000000000019884624838656``)."""


def num(x) -> str:
    """A cost as text: integers without ``.0``, others to 6 significant digits."""
    if x is None:
        return "-"
    if isinstance(x, bool | int):
        return str(x)
    if float(x).is_integer() and abs(x) < EXACT:
        return str(int(x))
    return f"{x:.6g}"


def sizes(stats: dict) -> str:
    """The product sizes a search went through, as one phrase."""
    parts = []
    if stats.get("reachable_states") is not None:
        part = f"{stats['reachable_states']} reachable product states"
        if stats.get("reachable_edges") is not None:
            part += f", {stats['reachable_edges']} edges"
        parts.append(part)
    if stats.get("product_states") is not None:
        parts.append(f"{stats['product_states']} nominal")
    if stats.get("nba_states") is not None:
        parts.append(f"nba with {stats['nba_states']} states")
    return "; ".join(parts) if parts else "product size unknown"


def render_plan(result: Result) -> str:
    """A result for people: per robot the prefix then the repeated suffix."""
    choice = result.stats.get("engine_choice")
    lines = [f"spec {result.spec}: engine {result.engine}"
             f"{' (auto)' if choice else ''}, "
             f"optimum over the {result.optimal_over}, alpha {num(result.alpha)}"]
    if result.status != "ok":
        lines.append(result.message or result.status)
        return "\n".join(lines)
    if result.plan is None:
        lines.append(f"no plan exists ({sizes(result.stats)} searched)")
        if result.explanation:
            lines.append("conflicting part of the task:")
            lines += [f"  {t}" for t in result.explanation]
        return "\n".join(lines)
    plan = result.plan
    lines.append(f"cost {num(result.cost)} = prefix {num(plan.prefix_cost)} "
                 f"+ {num(result.alpha)} x suffix {num(plan.suffix_cost)}; "
                 f"{certificate(result)}")
    width = max(len(r) for r in plan.robots)
    for robot in plan.robots:
        pre, suf = plan.path_of(robot)
        pre_text = " -> ".join(map(str, pre)) if pre else "(starts on the cycle)"
        suf_text = " -> ".join(map(str, suf))
        lines.append(f"  {robot:<{width}}  prefix: {pre_text}")
        lines.append(f"  {'':<{width}}  suffix: ({suf_text})^omega")
    lines.append(f"steps: prefix {len(plan.prefix)}, suffix {len(plan.suffix)}; "
                 f"{sizes(result.stats)}; {result.stats.get('seconds', 0):.3f} s")
    if result.pruned:
        lines += pruning(result.stats)
    if choice:
        lines.append(f"engine auto chose {choice}")
    return "\n".join(lines)


def certificate(result: Result) -> str:
    """How close to the optimum a plan is proven: "proven optimal" (gap 0) or
    its proven lower bound and gap (docs/semantics.md, "Certified, not only
    exact")."""
    if not result.gap:
        return "proven optimal (gap 0)"
    return f"lower bound {num(result.lower_bound)}, gap {100 * result.gap:.2f} %"


def pruning(stats: dict) -> list[str]:
    """What Algorithm 1 kept (|Q~_i|, growth iterations, the reduced product) and,
    after ``--compare-full``, the full model's optimum and the gap."""
    if stats.get("reduced_regions") is None:
        return []
    kept = ", ".join(f"{r} {n}" for r, n in stats["reduced_regions"].items())
    out = [f"pruned model: |Q~| {kept}; {stats.get('prune_iterations', 0)} growth "
           f"iterations; reduced product {stats.get('reduced_product_states')} "
           f"nominal, {num(stats.get('reachable_states'))} reachable"]
    if "full_cost" in stats:
        out.append(f"full model optimum {num(stats['full_cost'])}, pruning's "
                   f"optimality gap {num(stats.get('optimality_gap'))}")
    return out


def render_nba_stats(nba, seconds: float) -> str:
    """``ltlsym translate --stats``: states, edges, accepting states, time."""
    s = nba.stats()
    return (f"states: {s['states']}\nedges: {s['edges']}\n"
            f"accepting: {s['accepting']}\naps: {s['aps']}\nseconds: {seconds:.4f}")
