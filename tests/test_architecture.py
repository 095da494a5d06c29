"""The shape of the package, read from its source with `ast` (nothing is imported).

- No import cycle anywhere in drillsim/. An edge A -> B is any `import` or `from ...
  import` of B in A's file, at module level or inside a function or method: a deferred
  import is still a dependency, and a cycle through one breaks as soon as someone moves
  it to the top. Not edges: imports under `if TYPE_CHECKING:` (never executed), and the
  implicit import of a module's parent packages (Python's mechanics, not the code's
  choice). `from pkg import name` is an edge to the module pkg.name when that is a
  module, else to pkg.
- The CLI is layered one way (STYLE.md items 1 and 17): only drillsim.cli/__init__
  imports the command modules, each command module imports drillsim.cli._app and no
  other command, nothing outside drillsim/cli imports drillsim.cli (but
  drillsim/__main__.py, `python -m drillsim`, an entry point like the console script),
  and the CLI reaches
  the rest of drillsim through drillsim.api plus a few named presentation helpers.

The kernel boundary (drillsim/kernels imports nothing of pydantic, h5py, typer, yaml or
drillsim.config) is checked at run time by tests/test_kernel_boundary.py.
"""

from __future__ import annotations

import ast
import textwrap
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "drillsim"

# what the CLI may import from drillsim besides itself: the face, the exit codes, the
# version, and presentation (report text and labels, sweep status names and durations)
CLI_MAY_IMPORT = {
    "drillsim",  # __version__
    "drillsim.api",
    "drillsim.errors",
    "drillsim.agitator_fit",  # format_report
    "drillsim.tuning",  # CHANNEL_LABEL, HOOKLOAD_CHANNELS of the report table
    "drillsim.sweep",  # STATUS_OK, format_duration
}


# --------------------------------------------------------------------------- the graph
def modules_of(package_dir: Path) -> dict[str, tuple[Path, bool]]:
    """Dotted module name -> (file, is a package) for every .py file under package_dir."""
    found = {}
    for path in sorted(package_dir.rglob("*.py")):
        parts = list(path.relative_to(package_dir.parent).with_suffix("").parts)
        is_package = parts[-1] == "__init__"
        if is_package:
            parts = parts[:-1]
        found[".".join(parts)] = (path, is_package)
    return found


def _is_type_checking(test: ast.expr) -> bool:
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING")


def _import_nodes(node: ast.AST):
    """Every Import / ImportFrom below `node`, skipping `if TYPE_CHECKING:` bodies."""
    for child in ast.iter_child_nodes(node):
        if isinstance(child, (ast.Import, ast.ImportFrom)):
            yield child
        elif isinstance(child, ast.If) and _is_type_checking(child.test):
            for other in child.orelse:
                yield from _import_nodes(ast.Module(body=[other], type_ignores=[]))
        else:
            yield from _import_nodes(child)


def imports_of(module: str, modules: dict[str, tuple[Path, bool]]) -> set[str]:
    """The modules of `modules` that `module` imports (edges of the graph)."""
    path, is_package = modules[module]
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    here = module if is_package else module.rpartition(".")[0]

    def known(name: str) -> str | None:
        while name and name not in modules:  # `import a.b.c` where c is a name in a.b
            name = name.rpartition(".")[0]
        return name or None

    targets = set()
    for node in _import_nodes(tree):
        if isinstance(node, ast.Import):
            targets.update(known(alias.name) for alias in node.names)
            continue
        if node.level:  # relative: from . import x, from ..y import z
            base = here.split(".")
            base = base[: len(base) - (node.level - 1)]
            source = ".".join(base + ([node.module] if node.module else []))
        else:
            source = node.module or ""
        for alias in node.names:
            submodule = f"{source}.{alias.name}"
            targets.add(submodule if submodule in modules else known(source))
    targets.discard(None)
    targets.discard(module)
    return targets


def import_graph(package_dir: Path) -> dict[str, set[str]]:
    modules = modules_of(package_dir)
    return {name: imports_of(name, modules) for name in modules}


def tangled_groups(graph: dict[str, set[str]]) -> list[list[str]]:
    """The groups of two or more modules that all reach each other (Tarjan's strongly
    connected components), each sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    groups: list[list[str]] = []

    def visit(v: str) -> None:  # Tarjan; the package is small enough for recursion
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            group = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                group.append(w)
                if w == v:
                    break
            if len(group) > 1:
                groups.append(sorted(group))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return sorted(groups)


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """One shortest cycle (a -> b -> ... -> a) per tangled group of modules."""
    return [_one_cycle(graph, set(group), group[0]) for group in tangled_groups(graph)]


def _one_cycle(graph: dict[str, set[str]], group: set[str], start: str) -> list[str]:
    """A shortest path start -> ... -> start inside a strongly connected group."""
    paths = {start: [start]}
    frontier = [start]
    while frontier:
        nxt = []
        for v in frontier:
            for w in sorted(graph[v] & group):
                if w == start:
                    return paths[v] + [start]
                if w not in paths:
                    paths[w] = paths[v] + [w]
                    nxt.append(w)
        frontier = nxt
    raise AssertionError(f"{start} is in no cycle of {sorted(group)}")


def _describe(found: list[list[str]]) -> str:
    return "; ".join(" -> ".join(c) for c in found)


# --------------------------------------------------------------------------- drillsim
def test_the_graph_sees_the_package():
    graph = import_graph(PACKAGE)
    assert {"drillsim.api", "drillsim.cli", "drillsim.cli._app", "drillsim.kernels"} <= set(graph)
    assert "drillsim.cli._app" in graph["drillsim.cli.run"]
    assert "drillsim.api" in graph["drillsim.cli.run"]  # imported inside the command


def test_no_import_cycle_in_drillsim():
    graph = import_graph(PACKAGE)
    found = cycles(graph)
    groups = "; ".join(", ".join(g) for g in tangled_groups(graph))
    assert found == [], f"import cycles: {_describe(found)} (modules tangled: {groups})"


def test_cli_imports_go_one_way():
    graph = import_graph(PACKAGE)
    commands = {m for m in graph if m.startswith("drillsim.cli.")
                and m not in ("drillsim.cli._app", "drillsim.cli.__main__")}
    assert {"drillsim.cli.validate", "drillsim.cli.torque_drag", "drillsim.cli.run",
            "drillsim.cli.summary", "drillsim.cli.plot", "drillsim.cli.tune_friction",
            "drillsim.cli.fit_agitator", "drillsim.cli.sweep"} <= commands
    assert commands <= graph["drillsim.cli"], "drillsim.cli must import every command"
    for command in sorted(commands):
        cli_imports = {m for m in graph[command] if m.startswith("drillsim.cli")}
        assert cli_imports == {"drillsim.cli._app"}, f"{command} imports {cli_imports}"
    assert not {m for m in graph["drillsim.cli._app"] if m.startswith("drillsim.cli")}
    # drillsim.__main__ is `python -m drillsim`, an entry point like the console script
    outside = sorted(m for m, targets in graph.items() if not m.startswith("drillsim.cli")
                     and m != "drillsim.__main__"
                     and any(t.startswith("drillsim.cli") for t in targets))
    assert outside == [], f"{outside} import the command line"


def test_the_cli_reaches_drillsim_through_the_api():
    graph = import_graph(PACKAGE)
    for module in sorted(m for m in graph if m.startswith("drillsim.cli")):
        others = {t for t in graph[module] if not t.startswith("drillsim.cli")}
        assert others <= CLI_MAY_IMPORT, f"{module} imports {sorted(others - CLI_MAY_IMPORT)}"


def test_api_does_not_import_the_cli_or_typer():
    source = (PACKAGE / "api.py").read_text(encoding="utf-8")
    names = {alias.name.split(".")[0] for node in ast.walk(ast.parse(source))
             if isinstance(node, ast.Import) for alias in node.names}
    names |= {(node.module or "").split(".")[0] for node in ast.walk(ast.parse(source))
              if isinstance(node, ast.ImportFrom)}
    assert not names & {"typer", "rich", "click"}
    assert "drillsim.cli" not in import_graph(PACKAGE)["drillsim.api"]


# --------------------------------------------------------------------------- the checker
def _package(tmp_path: Path, files: dict[str, str]) -> Path:
    root = tmp_path / "pkg"
    for name, text in files.items():
        path = root / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(textwrap.dedent(text), encoding="utf-8")
    return root


def test_the_checker_names_a_cycle_through_a_deferred_import(tmp_path):
    root = _package(tmp_path, {
        "__init__.py": "",
        "a.py": "from pkg import b\n",
        "b.py": "def f():\n    from pkg.sub import c\n",
        "sub/__init__.py": "",
        "sub/c.py": "from .. import a\n",
        "d.py": "import pkg.a\n",
    })
    found = cycles(import_graph(root))
    assert found == [["pkg.a", "pkg.b", "pkg.sub.c", "pkg.a"]]
    assert _describe(found) == "pkg.a -> pkg.b -> pkg.sub.c -> pkg.a"


def test_the_checker_ignores_type_checking_and_parent_packages(tmp_path):
    root = _package(tmp_path, {
        "__init__.py": "from pkg.a import thing\n",
        "a.py": ("from typing import TYPE_CHECKING\nthing = 1\n"
                 "if TYPE_CHECKING:\n    from pkg.b import Other\nelse:\n    import json\n"),
        "b.py": "from pkg.a import thing\n",
    })
    graph = import_graph(root)
    assert graph["pkg.a"] == set()
    assert graph["pkg.b"] == {"pkg.a"}
    assert cycles(graph) == []


def test_the_checker_sees_a_package_and_its_submodule(tmp_path):
    root = _package(tmp_path, {
        "__init__.py": "",
        "tools/__init__.py": "from pkg.tools.fit import fit\nLABEL = 'x'\n",
        "tools/fit.py": "def fit():\n    from pkg.tools import LABEL\n",
    })
    assert cycles(import_graph(root)) == [["pkg.tools", "pkg.tools.fit", "pkg.tools"]]
