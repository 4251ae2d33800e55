"""The Python package's imports run one way, as the core's do (``src/lib.rs``): argument checks,
plan types, plans between states, trajectories, execution, batches and plots, the command line.

The modules are read with ``ast``, not imported: a module-level import of a higher layer, a cycle
among module-level imports, or an import inside a function fails, except where a convenience method
returns an object of a higher layer (``Plan.trajectory``) or a module needs an optional extra.
"""

from __future__ import annotations

import ast
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import ballplate

PACKAGE = Path(ballplate.__file__).parent

#: The layers, bottom up; a module imports only from its own layer or those below.
LAYERS: tuple[frozenset[str], ...] = (
    frozenset({"_core", "_checks", "parallel"}),  # the extension, argument checks, its threads
    frozenset({"planning", "steps", "reach", "paper"}),  # plan types, the maps of steps, the paper's plans
    frozenset({"between"}),  # plans between contact states
    frozenset({"trajectory"}),  # plans in time
    frozenset({"dynamics"}),  # the body's dynamics and the load that actuates a trajectory
    frozenset({"fastest"}),  # the fastest execution under limits, a body's among them
    frozenset({"comparison"}),  # the methods planned to one target, side by side
    frozenset({"execution", "dask", "plot", "animate", "figures"}),  # execution, batches, plots
    frozenset({"explore", "widgets"}),  # the explorer: its page (a subpackage) and its Jupyter widget
    frozenset({"cli"}),
    frozenset({"__init__"}),
)

#: The imports allowed inside a function: ``(module, function) -> imported module``. A convenience
#: method returning an object of a higher layer imports it there (and names its type for the
#: annotation under ``TYPE_CHECKING``); a module of an optional extra is imported where it is used.
IN_FUNCTION: dict[tuple[str, str], str] = {
    ("planning", "Plan.trajectory"): "trajectory",
    ("between", "CompositePlan.trajectory"): "trajectory",
    ("trajectory", "Trajectory.actuation"): "dynamics",
    ("trajectory", "CompositeTrajectory.actuation"): "dynamics",
    ("planning", "Plan.fastest"): "fastest",
    ("between", "CompositePlan.fastest"): "fastest",
    ("cli", "_map_on_dask"): "dask",
    # the explorer's server needs the explore extra (starlette, uvicorn)
    ("explore", "app"): "server",
    ("explore", "serve"): "server",  # ballplate.dask raises ImportError without the dask extra
}

#: The higher modules whose types a module names in annotations only (under ``TYPE_CHECKING``):
#: ``module -> imported modules``. The body a convenience method takes, the limits and the
#: profile a fastest trajectory carries.
ANNOTATIONS: dict[str, frozenset[str]] = {
    "planning": frozenset({"dynamics"}),
    "between": frozenset({"dynamics"}),
    "trajectory": frozenset({"fastest"}),
}

#: Third-party packages of optional extras, which a module imports where it needs them.
OPTIONAL = frozenset({"matplotlib", "mpl_toolkits", "tqdm"})


@dataclass(frozen=True)
class Import:
    module: str  # the importing module
    target: str  # a module of the package, or a third-party top-level package
    own: bool  # whether ``target`` is a module of the package
    function: str | None  # the qualified name of the function importing it, None at module level
    type_checking: bool  # under ``if TYPE_CHECKING:``
    line: int


def _targets(node: ast.Import | ast.ImportFrom, modules: set[str]) -> Iterator[tuple[str, bool]]:
    """The modules an import statement reads: the package's by their names, others by top level."""
    if isinstance(node, ast.Import):
        for alias in node.names:
            parts = alias.name.split(".")
            if parts[0] == "ballplate":
                yield (parts[1] if len(parts) > 1 else "__init__"), True
            else:
                yield parts[0], False
        return
    if node.level == 0 and not (node.module or "").startswith("ballplate"):
        yield (node.module or "").split(".")[0], False
        return
    base = (node.module or "").removeprefix("ballplate").lstrip(".")
    if base:
        yield base.split(".")[0], True
    else:  # from . import a, b: modules of the package, or names of its __init__
        for alias in node.names:
            yield (alias.name if alias.name in modules else "__init__"), True


def imports(module: str, source: str, modules: set[str]) -> list[Import]:
    """Every import statement of ``source`` with where it stands."""
    found: list[Import] = []

    def visit(node: ast.AST, function: str | None, scope: str, type_checking: bool) -> None:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, (ast.Import, ast.ImportFrom)):
                for target, own in _targets(child, modules):
                    found.append(Import(module, target, own, function, type_checking, child.lineno))
            elif isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)):
                name = getattr(child, "name", "<lambda>")
                visit(child, function or f"{scope}{name}", f"{scope}{name}.", type_checking)
            elif isinstance(child, ast.ClassDef):
                visit(child, function, f"{scope}{child.name}.", type_checking)
            elif isinstance(child, ast.If) and ast.unparse(child.test) in ("TYPE_CHECKING", "typing.TYPE_CHECKING"):
                for statement in child.body:
                    visit(ast.Module(body=[statement], type_ignores=[]), function, scope, True)
                for statement in child.orelse:
                    visit(ast.Module(body=[statement], type_ignores=[]), function, scope, type_checking)
            else:
                visit(child, function, scope, type_checking)

    visit(ast.parse(source), None, "", False)
    return found


def layer(module: str) -> int:
    return next(k for k, members in enumerate(LAYERS) if module in members)


def problems(sources: dict[str, str]) -> list[str]:
    """What breaks the layering among the modules ``sources`` (name -> source text)."""
    modules = set(sources) | {"_core"}
    out = [f"{m}: in no layer of LAYERS" for m in sorted(modules) if not any(m in members for members in LAYERS)]
    if out:
        return out
    found = [i for m, text in sorted(sources.items()) for i in imports(m, text, modules)]
    graph: dict[str, set[str]] = {m: set() for m in modules}
    for i in found:
        allowed = IN_FUNCTION.get((i.module, i.function or ""))
        where = f"{i.module}.py:{i.line}"
        if i.function is not None and not (allowed == i.target or (not i.own and i.target in OPTIONAL)):
            out.append(f"{where}: imports {i.target} inside {i.function}")
        if not i.own:
            continue
        convenience = i.target in {t for (m, _), t in IN_FUNCTION.items() if m == i.module}
        convenience |= i.target in ANNOTATIONS.get(i.module, frozenset())
        if i.function is None and layer(i.target) > layer(i.module) and not (i.type_checking and convenience):
            out.append(f"{where}: imports {i.target}, a higher layer")
        if i.function is None and not i.type_checking and i.target != i.module:
            graph[i.module].add(i.target)
    out.extend(f"import cycle: {' -> '.join(cycle)}" for cycle in _cycles(graph))
    return out


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """One cycle through each module that lies on one (depth-first search)."""
    cycles: list[list[str]] = []
    state: dict[str, int] = {}  # 1 on the stack, 2 done
    stack: list[str] = []

    def walk(node: str) -> None:
        state[node] = 1
        stack.append(node)
        for nxt in sorted(graph[node]):
            if state.get(nxt) == 1:
                cycles.append([*stack[stack.index(nxt) :], nxt])
            elif nxt not in state:
                walk(nxt)
        stack.pop()
        state[node] = 2

    for node in sorted(graph):
        if node not in state:
            walk(node)
    return cycles


def package_sources() -> dict[str, str]:
    """The package's modules and subpackages (by their ``__init__``), name -> source."""
    modules = {path.stem: path.read_text() for path in sorted(PACKAGE.glob("*.py"))}
    return modules | {path.parent.name: path.read_text() for path in sorted(PACKAGE.glob("*/__init__.py"))}


def test_the_package_imports_run_one_way():
    sources = package_sources()
    assert {"planning", "between", "trajectory", "execution", "cli"} <= set(sources)
    assert problems(sources) == []


def test_the_check_finds_cycles_upward_imports_and_imports_in_functions():
    # A made-up package in the real layers: planning imports between at module level (upward, and
    # a cycle with between's import of planning), and tests for a type inside a function.
    sources = {
        "_checks": "from . import _core\n",
        "planning": "from .between import CompositePlan\n\ndef simulate(p):\n    from .between import Geodesic\n",
        "between": "from .planning import Plan\n\nclass CompositePlan:\n    def trajectory(self):\n"
        "        from .trajectory import CompositeTrajectory\n",
        "trajectory": "import os\nfrom .between import CompositePlan\n\ndef write():\n    import csv\n",
    }
    found = problems(sources)
    assert "planning.py:1: imports between, a higher layer" in found
    assert "planning.py:4: imports between inside simulate" in found
    assert "trajectory.py:5: imports csv inside write" in found
    assert "import cycle: between -> planning -> between" in found
    assert len(found) == 4, found  # between's CompositePlan.trajectory is the allowed kind
    assert problems({**sources, "gadgets": ""}) == ["gadgets: in no layer of LAYERS"]
