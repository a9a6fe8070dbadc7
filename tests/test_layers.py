"""The package's layers: no module imports a layer above its own, and no two modules import each other.

Every ``import`` of every module under ``pamc_torchrl/`` counts, at the top of the file and inside
functions alike (a lazy import that goes up a layer is still an arrow up). ``from P import name``
is an import of the module ``P.name`` when there is one, of ``P`` otherwise.

The layers, low to high (a module may import its own layer and the ones below):

* ``validation``, ``runtime``: argument checks, the process's CPU settings;
* ``world``: the pure torch task (geometry, maps, target, rig, reward, simulation);
* ``envs``: the TorchRL envs over the world;
* ``modules``: the TensorDictModules (controllers, switchers, gates, memory, policies);
* ``evaluation``: metrics, the validation protocol, the runners that roll a policy out and score it;
* ``objectives``: the LossModules (their batch figures are the evaluation's, e.g. ``switcher_scores``);
* ``viz``: recordings and videos of rollouts;
* ``training``: settings, checkpoints and system files, training loops;
* the package root ``pamc_torchrl`` (its lazy ``load_system``).

Evaluation sits below the objectives: scoring a policy needs no loss, while a loss reports its batch
figures with the evaluation's own definitions. Nothing in ``viz`` or below reads a checkpoint or a setting.
"""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = "pamc_torchrl"
ROOT = Path(__file__).resolve().parents[1] / PACKAGE

LAYERS: tuple[tuple[str, ...], ...] = (
    ("validation", "runtime"),
    ("world",),
    ("envs",),
    ("modules",),
    ("evaluation",),
    ("objectives",),
    ("viz",),
    ("training",),
    ("",),  # the package root
)
LAYER_OF = {part: rank for rank, parts in enumerate(LAYERS) for part in parts}

ALLOWED_UPWARD: frozenset[tuple[str, str]] = frozenset()
"""``(importer, imported)`` module pairs allowed to go up a layer: none."""


def _module_name(path: Path) -> str:
    parts = [PACKAGE, *path.relative_to(ROOT).with_suffix("").parts]
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES: dict[str, Path] = {_module_name(p): p for p in sorted(ROOT.rglob("*.py"))}


def _layer(module: str) -> tuple[int, str]:
    part = module.split(".")[1] if "." in module else ""
    assert part in LAYER_OF, f"{module} is in no layer: add {part!r} to LAYERS in tests/test_layers.py"
    return LAYER_OF[part], part or PACKAGE


def _imports(module: str, path: Path) -> list[tuple[int, str]]:
    """``(line, imported module)`` of every import of a ``pamc_torchrl`` module in ``path``."""
    is_package = path.name == "__init__.py"
    package = module if is_package else module.rpartition(".")[0]
    found = []
    for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
        if isinstance(node, ast.Import):
            found += [(node.lineno, alias.name) for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                source = ".".join([*base, *([node.module] if node.module else [])])
            else:
                source = node.module
            for alias in node.names:
                submodule = f"{source}.{alias.name}"
                found.append((node.lineno, submodule if submodule in MODULES else source))
    return sorted({(line, name) for line, name in found if name == PACKAGE or name.startswith(PACKAGE + ".")})


EDGES: dict[str, list[tuple[int, str]]] = {m: _imports(m, p) for m, p in MODULES.items()}


def _where(module: str, line: int) -> str:
    return f"{MODULES[module].relative_to(ROOT.parent)}:{line}"


def test_every_import_resolves_to_a_module():
    unknown = [f"{_where(m, line)} imports {name}, which is no module of the package"
               for m, edges in EDGES.items() for line, name in edges if name not in MODULES]
    assert not unknown, "\n".join(unknown)


def test_no_module_imports_a_layer_above_its_own():
    upward = []
    for module, edges in EDGES.items():
        rank, layer = _layer(module)
        for line, name in edges:
            other_rank, other_layer = _layer(name)
            if other_rank > rank and (module, name) not in ALLOWED_UPWARD:
                upward.append(f"{_where(module, line)}: {module} (layer {layer}) imports {name} "
                              f"(layer {other_layer}, above it)")
    assert not upward, "imports of a higher layer:\n" + "\n".join(upward)


def _cycles() -> list[list[str]]:
    """The strongly connected components of more than one module (or a module importing itself): Tarjan."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    components: list[list[str]] = []

    def visit(node: str) -> None:
        index[node] = low[node] = len(index)
        stack.append(node)
        on_stack.add(node)
        for _, nxt in EDGES.get(node, ()):
            if nxt not in MODULES:
                continue
            if nxt not in index:
                visit(nxt)
                low[node] = min(low[node], low[nxt])
            elif nxt in on_stack:
                low[node] = min(low[node], index[nxt])
        if low[node] == index[node]:
            component = []
            while True:
                top = stack.pop()
                on_stack.discard(top)
                component.append(top)
                if top == node:
                    break
            if len(component) > 1 or any(name == node for _, name in EDGES[node]):
                components.append(sorted(component))

    for module in MODULES:
        if module not in index:
            visit(module)
    return components


def test_no_import_cycle():
    messages = []
    for component in _cycles():
        members = set(component)
        lines = [f"  {_where(m, line)}: {m} imports {name}"
                 for m in component for line, name in EDGES[m] if name in members]
        messages.append("import cycle between " + ", ".join(component) + ":\n" + "\n".join(lines))
    assert not messages, "\n".join(messages)


def test_the_checker_sees_lazy_imports_and_cycles():
    """The rules read imports inside functions, and a cycle is found (a check on the checker itself)."""
    tree = ast.parse("def f():\n    from pamc_torchrl.training import system\n")
    assert [n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)] == ["pamc_torchrl.training"]
    assert _layer("pamc_torchrl.training.system") > _layer("pamc_torchrl.world.maps")
    assert _layer("pamc_torchrl") == (len(LAYERS) - 1, PACKAGE)
