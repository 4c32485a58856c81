"""The import graph of ltlsym/: no circles, no arrow back up the layers, no
import inside a function but of an optional extra or a measured heavy one.

The graph is read from the source (``ast``), nothing is imported. An arrow
``a -> b`` means "module ``a`` runs ``import b``" at import time; imports under
``if TYPE_CHECKING:`` are annotations only and draw no arrow. Layers (and
docs/internals.md, "Layers") are listed bottom first; a unit is a top-level
module or subpackage of ltlsym and may import only units of lower layers
(within a unit, any module of it, without circles).
"""

from __future__ import annotations

import ast
import inspect
import itertools
from pathlib import Path

import pytest

from ltlsym import prune

PACKAGE = Path(__file__).resolve().parent.parent / "ltlsym"

LAYERS: tuple[tuple[str, ...], ...] = (
    ("errors",),                          # exceptions and their exit codes
    ("limits",),                          # resource limits
    ("progress",),                        # phases and progress as log lines
    ("ltl", "files", "options"),          # LTL; input files; option checks
    ("automata", "model"),                # Büchi automata; wTSs, problems, specs
    ("objective", "transfer", "plan"),    # what the engines search for; plans
    ("cbs",),                             # collision-free plans on one word
    ("engines", "prune", "lazy", "quantize"),  # contract, registry; wrappers
    ("explicit", "symbolic"),             # the exact engines
    ("events",),                          # plans with a bound, for large teams
    ("auto", "explain", "outputs"),       # one engine chosen; "no plan";
                                          # reports, pictures, waypoints
    ("api",),                             # the public calls
    ("running",),                         # many specs in parallel; the command line
    ("__main__", "__init__"),             # entry points
)

# inside ltlsym.model.spec, bottom first, the same rule: a module imports only
# modules of lower layers (docs/internals.md, ltlsym.model)
SPEC_LAYERS: tuple[tuple[str, ...], ...] = (
    ("text",),                            # key paths, values shown short
    ("load",),                            # files, YAML under the caps, Caps
    ("check",),                           # the Checker, the checked Workspace
    ("grid", "graph", "map"),             # one module per workspace kind
    ("kinds",),                           # the table: kind name -> checker
    ("robots", "rules", "task", "write"),  # robots; collision rules; task; writing
    ("groups",),                          # groups, with their collision rules
    ("problem",),                         # the whole spec
    ("__init__",),                        # the package's names
)

# import inside a function: optional extras; scipy where it is rare and costly
# (0.1-0.45 s to import, against 0.5 s for all of ltlsym); the public calls'
# translator and BDDs (dd: 0.15 s), loaded on first use, so that `import
# ltlsym` costs 0.14 s of CPU, not 0.4 s; and the command line's subcommands,
# each loading its own machinery when it runs (pictures, waypoints, batches:
# numpy, multiprocessing), so that a refused input costs the start-up alone;
# the map workspace kind (map files and their abstraction, 25-30 ms of CPU),
# loaded for a spec that gives a map
OPTIONAL = ("matplotlib", "PIL", "dask", "distributed", "yaml._yaml")
DEFERRED = {("ltlsym.symbolic.encoding", "numpy"),
            ("ltlsym.symbolic.encoding", "scipy.sparse"),
            ("ltlsym.symbolic.encoding", "scipy.sparse.csgraph"),
            ("ltlsym.model.maps", "scipy.ndimage"),
            ("ltlsym.model.spec.kinds", "ltlsym.model.spec.map"),
            ("ltlsym.prune", "scipy.sparse"),
            ("ltlsym.prune", "scipy.sparse.csgraph"),
            ("ltlsym.running.cli", "ltlsym.outputs.viz"),
            ("ltlsym.running.cli", "ltlsym.running.batch"),
            ("ltlsym.running.cli", "ltlsym.model.maps"),
            ("ltlsym.running.cli", "ltlsym.outputs.waypoints"),
            ("ltlsym.running.cli", "importlib"),
            ("ltlsym.api", "ltlsym.automata.translate"),
            ("ltlsym.api", "ltlsym.automata.hoa"),
            ("ltlsym.api", "ltlsym.objective"),
            ("ltlsym.api", "ltlsym.explain")}  # --version: package metadata, 0.2 s

def module_name(path: Path, root: Path = PACKAGE) -> str:
    """``ltlsym/model/wts.py`` -> ``ltlsym.model.wts`` (a package: its name)."""
    parts = [root.name, *path.relative_to(root).with_suffix("").parts]
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def modules(root: Path = PACKAGE) -> dict[str, Path]:
    """Every module of the package under ``root``, by dotted name."""
    return {module_name(p, root): p for p in sorted(root.rglob("*.py"))}


def _is_type_checking(node: ast.If) -> bool:
    test = node.test
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING")


def runtime_imports(tree: ast.AST):
    """``(import node, inside a function?)`` for every import that runs
    (those under ``if TYPE_CHECKING:`` do not)."""
    stack = [(tree, False)]
    while stack:
        node, in_def = stack.pop()
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.If) and _is_type_checking(child):
                for orelse in child.orelse:
                    stack.append((orelse, in_def))
                continue
            if isinstance(child, ast.Import | ast.ImportFrom):
                yield child, in_def
            inner = in_def or isinstance(child, ast.FunctionDef | ast.AsyncFunctionDef
                                         | ast.Lambda)
            stack.append((child, inner))


def imported_names(node: ast.Import | ast.ImportFrom, module: str,
                   is_package: bool) -> list[str]:
    """The absolute names an import statement of ``module`` names: the module
    after ``from``, and each ``from X import y`` as ``X.y`` (maybe a module)."""
    if isinstance(node, ast.Import):
        return [a.name for a in node.names]
    base = module.split(".") if is_package else module.split(".")[:-1]
    if node.level:
        base = base[:len(base) - node.level + 1]
        target = ".".join(base + ([node.module] if node.module else []))
    else:
        target = node.module or ""
    return [target] + [f"{target}.{a.name}" for a in node.names]


def resolve(name: str, known: dict[str, Path]) -> str | None:
    """The longest known module that ``name`` starts with."""
    while name and name not in known:
        name = name.rpartition(".")[0]
    return name or None


def import_graph(root: Path = PACKAGE):
    """``(arrows, inner)``: module -> set of package modules it imports, and
    every import inside a function as ``(module, imported name)``."""
    known = modules(root)
    arrows: dict[str, set[str]] = {m: set() for m in known}
    inner: list[tuple[str, str]] = []
    for m, path in known.items():
        tree = ast.parse(path.read_text(encoding="utf-8"), str(path))
        for node, in_def in runtime_imports(tree):
            names = imported_names(node, m, path.name == "__init__.py")
            inside = names[0].split(".")[0] == root.name
            if isinstance(node, ast.ImportFrom):
                # ``from X import y`` loads X.y when it is a module, else X
                names = names[1:] if inside else names[:1]
            targets = {resolve(n, known) if inside else n for n in names}
            if in_def:
                inner += [(m, t) for t in sorted(t for t in targets if t)]
            # a module always loads its own packages first: no arrow
            arrows[m] |= {t for t in targets if t in known and t != m
                          and not m.startswith(t + ".")}
    return arrows, inner


def circles(arrows: dict[str, set[str]]) -> list[frozenset[str]]:
    """The strongly connected components of more than one module (Tarjan,
    iterative)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    on_stack: set[str] = set()
    stack: list[str] = []
    out: list[frozenset[str]] = []
    counter = itertools.count()
    for start in sorted(arrows):
        if start in index:
            continue
        work = [(start, iter(sorted(arrows[start])))]
        index[start] = low[start] = next(counter)
        stack.append(start)
        on_stack.add(start)
        while work:
            v, it = work[-1]
            w = next(it, None)
            if w is not None:
                if w not in index:
                    index[w] = low[w] = next(counter)
                    stack.append(w)
                    on_stack.add(w)
                    work.append((w, iter(sorted(arrows.get(w, ())))))
                elif w in on_stack:
                    low[v] = min(low[v], index[w])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[v])
            if low[v] == index[v]:
                comp = set()
                while True:
                    u = stack.pop()
                    on_stack.discard(u)
                    comp.add(u)
                    if u == v:
                        break
                if len(comp) > 1:
                    out.append(frozenset(comp))
    return out


def unit(module: str) -> str:
    """The top-level module or subpackage of ltlsym that ``module`` is in."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "__init__"


def layer_of(name: str) -> int:
    for k, names in enumerate(LAYERS):
        if name in names:
            return k
    raise KeyError(f"{name} is in no layer of LAYERS: add it")


def upward_arrows(arrows: dict[str, set[str]]) -> list[str]:
    """Arrows from a unit to one of its own layer or a higher one."""
    bad = []
    for a, targets in sorted(arrows.items()):
        for b in sorted(targets):
            ua, ub = unit(a), unit(b)
            if ua != ub and layer_of(ub) >= layer_of(ua):
                bad.append(f"{a} -> {b} ({ua}: layer {layer_of(ua)}, "
                           f"{ub}: layer {layer_of(ub)})")
    return bad


# --- the package ---------------------------------------------------------------

ARROWS, INNER = import_graph()


def test_every_unit_has_a_layer():
    units = {unit(m) for m in ARROWS}
    listed = {u for names in LAYERS for u in names}
    assert units == listed


def test_no_import_circles():
    assert [sorted(c) for c in circles(ARROWS)] == []


def test_no_arrow_back_up_the_layers():
    assert upward_arrows(ARROWS) == []


def spec_layer(module: str) -> int:
    """The layer of a module of ltlsym.model.spec in SPEC_LAYERS."""
    name = module.removeprefix("ltlsym.model.spec").lstrip(".") or "__init__"
    return next(k for k, names in enumerate(SPEC_LAYERS) if name in names)


def test_the_spec_package_is_layered_too():
    inside = sorted(m for m in ARROWS if m.startswith("ltlsym.model.spec"))
    listed = {n for names in SPEC_LAYERS for n in names}
    assert {m.removeprefix("ltlsym.model.spec").lstrip(".") or "__init__"
            for m in inside} == listed
    up = [f"{a} -> {b}" for a in inside for b in sorted(ARROWS[a])
          if b.startswith("ltlsym.model.spec.") and spec_layer(b) >= spec_layer(a)]
    assert up == []


def test_imports_inside_functions_are_optional_extras():
    def allowed(m: str, name: str) -> bool:
        return (name.split(".")[0] in OPTIONAL or name.startswith(OPTIONAL)
                or (m, name) in DEFERRED)

    assert [(m, name) for m, name in INNER if not allowed(m, name)] == []


# --- the checker itself, on small packages written here ------------------------

def write_package(root: Path, files: dict[str, str]) -> Path:
    """A package ``root/pkg`` made of ``files`` (relative path -> source)."""
    pkg = root / "pkg"
    for rel, text in files.items():
        path = pkg / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    return pkg


def test_finds_a_circle_through_a_relative_import(tmp_path):
    pkg = write_package(tmp_path, {
        "__init__.py": "",
        "a.py": "from .b import f\n",
        "sub/__init__.py": "",
        "b.py": "def f():\n    return 1\nfrom .sub import c\n",
        "sub/c.py": "from .. import a\n",
    })
    arrows, _ = import_graph(pkg)
    assert arrows["pkg.sub.c"] == {"pkg.a"}
    assert circles(arrows) == [frozenset({"pkg.a", "pkg.b", "pkg.sub.c"})]


def test_annotations_only_and_own_package_draw_no_arrow(tmp_path):
    pkg = write_package(tmp_path, {
        "__init__.py": "from .a import x\n",
        "a.py": ("from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n"
                 "    from .b import y\nx = 1\n"),
        "b.py": "from .a import x\nfrom . import a\ny = 2\n",
    })
    arrows, inner = import_graph(pkg)
    assert arrows == {"pkg": {"pkg.a"}, "pkg.a": set(), "pkg.b": {"pkg.a"}}
    assert circles(arrows) == [] and inner == []


def test_finds_imports_inside_functions(tmp_path):
    pkg = write_package(tmp_path, {
        "__init__.py": "",
        "a.py": "def f():\n    from . import b\n    import json\n    return b, json\n",
        "b.py": "",
    })
    arrows, inner = import_graph(pkg)
    assert sorted(inner) == [("pkg.a", "json"), ("pkg.a", "pkg.b")]
    assert arrows["pkg.a"] == {"pkg.b"}


@pytest.mark.parametrize("arrow, bad", [(("api", "running"), True),
                                        (("running", "api"), False),
                                        (("model", "automata"), True),
                                        (("prune", "model"), False)])
def test_an_arrow_up_or_sideways_is_refused(arrow, bad):
    a, b = arrow
    arrows = {f"ltlsym.{a}": {f"ltlsym.{b}.x" if b == "model" else f"ltlsym.{b}"}}
    assert bool(upward_arrows(arrows)) == bad


# --- one copy of each policy ---------------------------------------------------

def option_defaults(source: str, names) -> list[tuple[str, str, str]]:
    """``(function, parameter, default as written)`` for every parameter named
    in ``names`` that has a default, in every function of ``source``."""
    out = []
    for node in ast.walk(ast.parse(source)):
        if not isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            continue
        args = node.args
        positional = args.posonlyargs + args.args
        pairs = list(zip(positional[len(positional) - len(args.defaults):],
                         args.defaults, strict=True))
        pairs += [(a, d) for a, d in zip(args.kwonlyargs, args.kw_defaults,
                                         strict=True) if d is not None]
        out += [(node.name, a.arg, ast.unparse(d)) for a, d in pairs if a.arg in names]
    return out


def test_pruning_defaults_are_written_once_in_prune_options():
    """Every default of a pruning option in ltlsym/prune.py is read from
    PRUNE_OPTIONS (``PRUNE_OPTIONS['order']``), never written again; the entry
    points take each option with its default."""
    names = set(prune.PRUNE_OPTIONS)
    found = option_defaults((PACKAGE / "prune.py").read_text(), names)
    assert {f for f, _, _ in found} >= {"solve_pruned", "grow_domains",
                                        "initial_domains"}
    for fn, name, default in found:
        assert default == f"PRUNE_OPTIONS[{name!r}]", (fn, name, default)
    params = inspect.signature(prune.solve_pruned).parameters
    for name, default in prune.PRUNE_OPTIONS.items():
        assert params[name].default == default, name


def test_a_default_written_out_again_is_found():
    source = ("def f(a, order='min', *, seed=PRUNE_OPTIONS['seed'], labels='all'):\n"
              "    pass\n")
    found = option_defaults(source, {"order", "seed", "labels"})
    assert sorted(found) == [("f", "labels", "'all'"), ("f", "order", "'min'"),
                             ("f", "seed", "PRUNE_OPTIONS['seed']")]
