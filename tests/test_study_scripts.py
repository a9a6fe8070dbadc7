"""The Python scripts under docs/runs/ (the studies' scripts that rebuild their figures), examples/ and scripts/ keep
up with the library: each compiles, each name it imports from pamc_torchrl (or from a script beside it, or in a folder
its ``sys.path.insert`` adds) exists and is not deprecated, each attribute it reads off an imported pamc_torchrl
module (``K.PIXELS``) exists, and each call of an imported pamc_torchrl function or class passes arguments its
signature takes.

Nothing here runs a script: each is parsed with :mod:`ast`, and only the pamc_torchrl modules it names are imported.
A failure names the file, the line and what is missing, and where it went when the library knows."""

from __future__ import annotations

import ast
import importlib
import importlib.util
import inspect
import types
import warnings
from functools import lru_cache
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
PACKAGE = "pamc_torchrl"
SCRIPTS = sorted(p for folder in ("docs/runs", "examples", "scripts") for p in (REPO / folder).rglob("*.py"))

MOVED_MODULES = {
    "pamc_torchrl.modules.switcher": "pamc_torchrl.modules.switchers (labels, learned, combine)",
    "pamc_torchrl.modules.motion": "pamc_torchrl.modules.switchers.gates.still_view",
    "pamc_torchrl.modules.onset": "pamc_torchrl.modules.switchers.gates.onset",
    "pamc_torchrl.modules.consensus": "pamc_torchrl.modules.switchers.gates.consensus",
    "pamc_torchrl.viz.camera": "pamc_torchrl.world.camera",
    "pamc_torchrl.objectives.gate": "pamc_torchrl.objectives.loss_mask",
}
"""Modules that moved, by their former name."""
REPLACED_NAMES = {
    "make_shipped_policy": "pamc_torchrl.training.system.load_system (or load_system_parts + compose_system) "
                           "with checkpoints/system.yaml",
    "load_vision_models": "pamc_torchrl.training.system.load_system_parts(load_system_spec('checkpoints/system.yaml'))",
    "evaluate_shipped_vision_system": "pamc_torchrl.training.phase2.evaluate_system(policy_name, "
                                      "load_system_spec('checkpoints/system.yaml'), ...)",
    "ControllerGate": "pamc_torchrl.objectives.ControllerMask",
}
"""Names that are gone, and what took their place."""
REPLACED_PREFIXES = {
    "SHIPPED_": "the system file: pamc_torchrl.training.system.load_system_spec('checkpoints/system.yaml') "
                "(its switcher, gates and memory sections)",
}


def _rel(path: Path) -> str:
    return str(path.relative_to(REPO))


@lru_cache(maxsize=None)
def _library_index(definitions_only: bool) -> dict[str, list[str]]:
    """Each top-level name of a pamc_torchrl module, to the modules that bind it (read, not imported);
    ``definitions_only``: where it is defined, not where it is re-exported."""
    index: dict[str, list[str]] = {}
    for file in sorted((REPO / PACKAGE).rglob("*.py")):
        parts = file.relative_to(REPO).with_suffix("").parts
        module = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        for name in _top_level_names(ast.parse(file.read_text(), str(file)), with_imports=not definitions_only):
            index.setdefault(name, []).append(module)
    return index


def _top_level_names(tree: ast.Module, with_imports: bool = True) -> set[str]:
    """The names a module binds at its top level (also inside top-level if / try / with / for blocks); without
    ``with_imports``, those its imports bind are left out."""
    names: set[str] = set()

    def targets(node: ast.AST) -> None:
        if isinstance(node, ast.Name):
            names.add(node.id)
        elif isinstance(node, (ast.Tuple, ast.List)):
            for element in node.elts:
                targets(element)
        elif isinstance(node, ast.Starred):
            targets(node.value)

    def visit(body: list[ast.stmt]) -> None:
        for node in body:
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
                names.add(node.name)
            elif isinstance(node, ast.Assign):
                for target in node.targets:
                    targets(target)
            elif isinstance(node, (ast.AnnAssign, ast.AugAssign)):
                targets(node.target)
            elif isinstance(node, (ast.For, ast.AsyncFor)):
                targets(node.target)
                visit(node.body + node.orelse)
            elif isinstance(node, (ast.With, ast.AsyncWith)):
                for item in node.items:
                    if item.optional_vars is not None:
                        targets(item.optional_vars)
                visit(node.body)
            elif isinstance(node, (ast.Import, ast.ImportFrom)) and with_imports:
                for alias in node.names:
                    names.add(alias.asname or alias.name.split(".")[0])
            elif isinstance(node, ast.If):
                visit(node.body + node.orelse)
            elif isinstance(node, ast.Try):
                visit(node.body + node.orelse + node.finalbody)
                for handler in node.handlers:
                    visit(handler.body)
            for child in ast.walk(node):
                if isinstance(child, ast.NamedExpr):
                    targets(child.target)

    visit(tree.body)
    return names


def _where_module_went(module: str) -> str:
    for old, new in MOVED_MODULES.items():
        if module == old or module.startswith(old + "."):
            return f"; it moved to {new}"
    last = module.rsplit(".", 1)[-1]
    known = sorted({m for ms in _library_index(False).values() for m in ms if m.rsplit(".", 1)[-1] == last})
    return f"; a module of that name: {', '.join(known)}" if known else ""


def _where_name_went(name: str, module: str) -> str:
    if name in REPLACED_NAMES:
        return f"; use {REPLACED_NAMES[name]}"
    for prefix, new in REPLACED_PREFIXES.items():
        if name.startswith(prefix):
            return f"; the shipped settings are in {new}"
    defined = [m for m in _library_index(True).get(name, []) if m != module]
    if defined:
        return f"; it is defined in {', '.join(defined)}"
    exported = [m for m in _library_index(False).get(name, []) if m != module]
    return f"; it is importable from {', '.join(sorted(exported, key=len))}" if exported else ""


@lru_cache(maxsize=None)
def _import(module: str) -> tuple[object | None, str | None]:
    """The module, or None and why it cannot be imported."""
    try:
        return importlib.import_module(module), None
    except ModuleNotFoundError as error:
        if error.name and (module == error.name or module.startswith(error.name + ".")):
            return None, "no such module"
        return None, f"importing it fails: {type(error).__name__}: {error}"
    except Exception as error:  # noqa: BLE001 - report any failing import with its message
        return None, f"importing it fails: {type(error).__name__}: {error}"


def _has(module_name: str, module: object, name: str) -> bool:
    if hasattr(module, name):
        return True
    try:
        return importlib.util.find_spec(f"{module_name}.{name}") is not None
    except (ImportError, ValueError):
        return False


def _deprecated(module: object, name: str) -> str | None:
    """The warning a deprecated name gives when it is read (``ControllerGate``: ``ControllerMask``), else None."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        getattr(module, name, None)
    found = [w for w in caught if issubclass(w.category, (DeprecationWarning, FutureWarning))]
    return str(found[0].message) if found else None


def _search_dirs(path: Path, tree: ast.Module) -> list[Path]:
    """The script's folder, and the folders its ``sys.path.insert(0, ...)`` / ``append(...)`` calls add (those whose
    argument is built from literals, ``__file__`` and ``Path``; a relative path counts from the repository)."""
    folders = [path.parent]
    for node in ast.walk(tree):
        if not (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute)
                and node.func.attr in ("insert", "append") and isinstance(node.func.value, ast.Attribute)
                and node.func.value.attr == "path" and isinstance(node.func.value.value, ast.Name)
                and node.func.value.value.id == "sys" and node.args):
            continue
        try:
            # only literals, str, Path and __file__ are at hand: the script itself does not run
            value = eval(compile(ast.Expression(node.args[-1]), str(path), "eval"),  # noqa: S307
                         {"__builtins__": {"str": str}, "Path": Path, "__file__": str(path)})
        except Exception:  # noqa: BLE001 - a path we cannot work out is not checked
            continue
        folder = Path(value)
        folders.append(folder if folder.is_absolute() else REPO / folder)
    return folders


@lru_cache(maxsize=None)
def _sibling_names(file: Path) -> frozenset[str] | None:
    """The top-level names of a script beside another, or None when it star-imports (then anything may be there)."""
    tree = ast.parse(file.read_text(), str(file))
    if any(isinstance(n, ast.ImportFrom) and any(a.name == "*" for a in n.names) for n in tree.body):
        return None
    return frozenset(_top_level_names(tree))


def _problems(path: Path) -> list[str]:
    source = path.read_text()
    where = _rel(path)
    try:
        tree = ast.parse(source, where)
        compile(tree, where, "exec")
    except SyntaxError as error:
        return [f"{where}:{error.lineno}: does not compile: {error.msg}"]
    problems: list[str] = []
    folders = _search_dirs(path, tree)
    module_aliases: dict[str, str] = {}
    """A local name bound to a pamc_torchrl module (``import pamc_torchrl.x as m``, ``from pamc_torchrl.envs import
    keys as K``), to that module's name."""
    imported: dict[str, tuple[str, object]] = {}
    """A local name bound to a function or class of pamc_torchrl, to ``(module.name, the object)``."""

    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.split(".")[0] != PACKAGE:
                    continue
                module, why = _import(alias.name)
                if module is None:
                    problems.append(f"{where}:{node.lineno}: import {alias.name}: {why}"
                                    f"{_where_module_went(alias.name)}")
                elif alias.asname:
                    module_aliases[alias.asname] = alias.name
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            top = node.module.split(".")[0]
            if top == PACKAGE:
                module, why = _import(node.module)
                if module is None:
                    problems.append(f"{where}:{node.lineno}: from {node.module} import ...: {why}"
                                    f"{_where_module_went(node.module)}")
                    continue
                for alias in node.names:
                    if alias.name == "*":
                        continue
                    if not _has(node.module, module, alias.name):
                        problems.append(f"{where}:{node.lineno}: from {node.module} import {alias.name}: "
                                        f"{node.module} has no {alias.name!r}"
                                        f"{_where_name_went(alias.name, node.module)}")
                        continue
                    if (message := _deprecated(module, alias.name)) is not None:
                        problems.append(f"{where}:{node.lineno}: from {node.module} import {alias.name}: deprecated: "
                                        f"{message}")
                    elif isinstance(getattr(module, alias.name, None), types.ModuleType):
                        module_aliases[alias.asname or alias.name] = f"{node.module}.{alias.name}"
                    elif callable(getattr(module, alias.name, None)):
                        imported[alias.asname or alias.name] = (f"{node.module}.{alias.name}",
                                                                getattr(module, alias.name))
            elif "." not in node.module:
                sibling = next((f / f"{node.module}.py" for f in folders if (f / f"{node.module}.py").is_file()), None)
                if sibling is None:
                    continue  # another package (numpy, cv2, ...): not this test's concern
                names = _sibling_names(sibling.resolve())
                for alias in node.names:
                    if names is not None and alias.name != "*" and alias.name not in names:
                        problems.append(f"{where}:{node.lineno}: from {node.module} import {alias.name}: "
                                        f"{_rel(sibling.resolve())} defines no {alias.name!r}")

    # attributes read off a pamc_torchrl module bound to a name: K.PIXELS, checkpoint.load_switcher
    stored = {(n.value.id, n.attr) for n in ast.walk(tree) if isinstance(n, ast.Attribute)
              and isinstance(n.ctx, ast.Store) and isinstance(n.value, ast.Name)}
    seen: set[tuple[str, str]] = set()
    for node in ast.walk(tree):
        if not (isinstance(node, ast.Attribute) and isinstance(node.ctx, ast.Load) and isinstance(node.value, ast.Name)
                and node.value.id in module_aliases):
            continue
        key = (node.value.id, node.attr)
        if key in stored or key in seen:
            continue
        seen.add(key)
        module_name = module_aliases[node.value.id]
        module, _ = _import(module_name)
        if module is not None and not _has(module_name, module, node.attr):
            problems.append(f"{where}:{node.lineno}: {node.value.id}.{node.attr}: {module_name} has no "
                            f"{node.attr!r}{_where_name_went(node.attr, module_name)}")
    problems += _call_problems(where, tree, imported, module_aliases, stored)
    return sorted(set(problems), key=lambda p: (int(p.split(":")[1]), p))


def _call_problems(where: str, tree: ast.Module, imported: dict[str, tuple[str, object]],
                   module_aliases: dict[str, str], stored: set[tuple[str, str]]) -> list[str]:
    """Calls of pamc_torchrl's functions and classes whose arguments their signature no longer takes (a keyword
    that was renamed or removed, too many positional arguments, a required one missing). A call with ``*args`` or
    ``**kwargs``, or of a name the script rebinds, is not checked."""
    rebound = {n.id for n in ast.walk(tree) if isinstance(n, ast.Name) and isinstance(n.ctx, (ast.Store, ast.Del))}
    rebound |= {n.name for n in ast.walk(tree) if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef))}
    problems = []
    for node in ast.walk(tree):
        if not isinstance(node, ast.Call):
            continue
        target = None
        if isinstance(node.func, ast.Name) and node.func.id in imported and node.func.id not in rebound:
            target = imported[node.func.id]
        elif (isinstance(node.func, ast.Attribute) and isinstance(node.func.value, ast.Name)
              and node.func.value.id in module_aliases and (node.func.value.id, node.func.attr) not in stored):
            module, _ = _import(module_aliases[node.func.value.id])
            obj = getattr(module, node.func.attr, None)
            if callable(obj) and not isinstance(obj, types.ModuleType):
                target = (f"{module_aliases[node.func.value.id]}.{node.func.attr}", obj)
        if target is None or any(isinstance(a, ast.Starred) for a in node.args) or \
                any(k.arg is None for k in node.keywords):
            continue
        name, obj = target
        try:
            signature = inspect.signature(obj)
        except (TypeError, ValueError):  # a builtin or an object without a signature
            continue
        try:
            signature.bind(*node.args, **{k.arg: k.value for k in node.keywords})
        except TypeError as error:
            problems.append(f"{where}:{node.lineno}: {name}(...) is called with arguments it does not take: {error} "
                            f"(its parameters: {', '.join(signature.parameters)})")
    return problems


def test_there_are_scripts_to_check():
    assert any(_rel(p).startswith("docs/runs/") for p in SCRIPTS)


@pytest.mark.parametrize("path", SCRIPTS, ids=_rel)
def test_script_compiles_and_its_imports_resolve(path):
    problems = _problems(path)
    assert not problems, "the script no longer matches the library:\n" + "\n".join(problems)
