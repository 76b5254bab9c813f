"""The package's layers import one way only (README, "Layout"):

    common < model < readers < curves < fitting < sampling < writers < analysis
           < pipeline < the public API (spline_cli/__init__, _api) < cli

A module imports from its own layer or a lower one, never another module's
private (``_``-prefixed) names, and the import graph has no cycle.  Imports
inside functions count too: they are how the CLI stays light at start-up,
not a way around the direction.  Imports for type checkers only (under
``if TYPE_CHECKING:``) are annotations, never run, and do not count.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parent.parent / "spline_cli"
LAYERS = ("common", "model", "readers", "curves", "fitting", "sampling", "writers", "analysis", "pipeline", "api",
          "cli")


def module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def layer_of(module: str) -> str:
    parts = module.split(".")
    if len(parts) == 1 or parts[1] in ("_api", "__main__"):
        return "cli" if parts[-1] == "__main__" else "api"
    return parts[1]


MODULES = {module_name(path): path for path in sorted(PACKAGE.rglob("*.py"))}


def imports(module: str) -> list[tuple[str, tuple[str, ...], int]]:
    """(imported module, names taken from it, line) for every import in ``module``."""
    tree = ast.parse(MODULES[module].read_text(encoding="utf-8"))
    package = module if MODULES[module].name == "__init__.py" else module.rsplit(".", 1)[0]
    typing_only = {id(node) for block in ast.walk(tree) if isinstance(block, ast.If)
                   and isinstance(block.test, ast.Name) and block.test.id == "TYPE_CHECKING"
                   for statement in block.body for node in ast.walk(statement)}
    found = []
    for node in ast.walk(tree):
        if id(node) in typing_only:
            continue
        if isinstance(node, ast.Import):
            found += [(alias.name, (), node.lineno) for alias in node.names if alias.name.startswith("spline_cli")]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if not target.startswith("spline_cli"):
                continue
            names = tuple(alias.name for alias in node.names)
            submodules = [f"{target}.{name}" for name in names if f"{target}.{name}" in MODULES]
            if submodules:  # ``from spline_cli.curves import cardinal``: the module itself
                found += [(name, (), node.lineno) for name in submodules]
            else:
                found.append((target, names, node.lineno))
    return found


def test_the_layers_cover_every_module():
    assert {layer_of(module) for module in MODULES} <= set(LAYERS)


@pytest.mark.parametrize("module", sorted(MODULES))
def test_imports_go_to_the_same_or_a_lower_layer(module):
    rank = LAYERS.index(layer_of(module))
    upward = [f"line {line}: {target}" for target, _, line in imports(module)
              if target in MODULES and LAYERS.index(layer_of(target)) > rank]
    assert not upward, f"{module} imports upward: {upward}"


@pytest.mark.parametrize("module", sorted(MODULES))
def test_no_module_imports_another_modules_private_names(module):
    private = [f"line {line}: {target}.{name}" for target, names, line in imports(module) for name in names
               if name.startswith("_") and not name.startswith("__") and target != module]
    assert not private, f"{module} takes private names: {private}"


def test_the_import_graph_has_no_cycle():
    graph = {module: sorted({target for target, _, _ in imports(module) if target in MODULES and target != module})
             for module in MODULES}
    # a package's __init__ importing its own submodules is how a package is assembled, not a cycle
    for module, targets in graph.items():
        if MODULES[module].name == "__init__.py":
            graph[module] = [target for target in targets if not target.startswith(module + ".")]
        graph[module] = [target for target in graph[module] if not module.startswith(target + ".")
                         or MODULES[target].name != "__init__.py"]
    state: dict[str, int] = {}
    path: list[str] = []

    def visit(module: str) -> None:
        state[module] = 1
        path.append(module)
        for target in graph[module]:
            if state.get(target) == 1:
                cycle = path[path.index(target):] + [target]
                pytest.fail("import cycle: " + " -> ".join(cycle))
            if target not in state:
                visit(target)
        path.pop()
        state[module] = 2

    for module in sorted(graph):
        if module not in state:
            visit(module)


def test_the_cli_is_the_only_layer_that_imports_click():
    users = sorted(module for module, path in MODULES.items()
                   if "import click" in path.read_text(encoding="utf-8") and layer_of(module) != "cli")
    assert users == []
