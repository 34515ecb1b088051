"""The packages' one-way dependencies, checked on the real import graph (every module's AST, lazy imports included).

firmware_params is data both sides read; cfswarm.lpv is a design library both may use and that uses
neither; sim sees cfswarm only through its contract (transport, state and config types, the shared
compiler); cfswarm reaches sim only through cfswarm.backend, where a backend is picked. And the numba
cache key of a package covers every module its kernels can read a constant or a kernel from.
"""

from __future__ import annotations

import ast
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import pytest

from cfswarm import jit as cfswarm_jit
from sim import jit as sim_jit

ROOT = Path(__file__).resolve().parents[2]
PACKAGES = ("cfswarm", "sim", "firmware_params")
LPV = "cfswarm.lpv"
BACKEND = "cfswarm.backend"
CONTRACT = frozenset({
    "cfswarm",  # the package itself (its __init__ holds only the version)
    "cfswarm.transport",
    "cfswarm.swarm_state",
    "cfswarm.sim_config",
    "cfswarm.jit",  # the compiler options both packages' kernels share
    "cfswarm.setpoint_wire",  # the setpoint quantiser, as cflib encodes: the cflib backend's and the radio's
})


@dataclass(frozen=True)
class Import:
    """One import statement's target: the importing module, where it stands, the project module it loads."""

    module: str
    path: Path
    line: int
    target: str
    module_level: bool  # False inside a function: run only when called
    name: str = ""  # the name taken from the target by `from target import name`

    def __str__(self) -> str:
        return f"{self.path.relative_to(ROOT)}:{self.line}: imports {self.target}"


@cache
def modules() -> dict[str, Path]:
    """Every module of the project's packages, by dotted name."""
    found = {}
    for package in PACKAGES:
        for path in (ROOT / package).rglob("*.py"):
            parts = list(path.relative_to(ROOT).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts.pop()
            found[".".join(parts)] = path
    return found


def _statements(tree: ast.AST, in_function: bool = False):
    """(node, inside a function) for every node, so lazy imports are found and told apart."""
    for child in ast.iter_child_nodes(tree):
        yield child, in_function
        nested = in_function or isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda))
        yield from _statements(child, nested)


def _resolve(module: str, path: Path, node: ast.ImportFrom) -> list[tuple[str, str]]:
    """(module, name) a `from X import a, b` loads: (X.a, "") where that is a module, else (X, a); relative resolved."""
    base = node.module or ""
    if node.level:
        package = module.split(".") if path.name == "__init__.py" else module.split(".")[:-1]
        package = package[: len(package) - (node.level - 1)]
        base = ".".join(package + ([base] if base else []))
    return [(f"{base}.{alias.name}", "") if f"{base}.{alias.name}" in modules() else (base, alias.name)
            for alias in node.names]


@cache
def imports() -> tuple[Import, ...]:
    """Every import of a project module by a project module, with file and line."""
    found = []
    for module, path in sorted(modules().items()):
        for node, in_function in _statements(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Import):
                targets = [(alias.name, "") for alias in node.names]
            elif isinstance(node, ast.ImportFrom):
                targets = _resolve(module, path, node)
            elif (isinstance(node, ast.Call) and getattr(node.func, "attr", getattr(node.func, "id", "")) == "import_module"
                  and node.args and isinstance(node.args[0], ast.Constant) and isinstance(node.args[0].value, str)):
                targets = [(node.args[0].value, "")]
            else:
                continue
            found += [Import(module, path, node.lineno, target, not in_function, name)
                      for target, name in targets if target.split(".")[0] in PACKAGES]
    return tuple(found)


def in_package(module: str, package: str) -> bool:
    return module == package or module.startswith(package + ".")


def assert_none(rule, broken: str) -> None:
    """Fail naming every import (file:line) that the rule picks out."""
    problems = list(dict.fromkeys(str(item) for item in imports() if rule(item)))
    assert not problems, f"{broken}:\n" + "\n".join(problems)


def test_the_graph_sees_lazy_imports_and_names_their_line():
    lazy = [item for item in imports() if item.module == BACKEND and in_package(item.target, "sim")]
    assert lazy and not any(item.module_level for item in lazy)
    assert all(item.line > 1 for item in lazy)


def test_sim_imports_only_the_contract_of_cfswarm():
    assert_none(lambda i: in_package(i.module, "sim") and in_package(i.target, "cfswarm")
                and i.target not in CONTRACT and not in_package(i.target, LPV),
                "sim imports cfswarm modules outside its contract")


def test_sim_uses_only_the_public_names_of_the_lpv_library():
    assert_none(lambda i: in_package(i.module, "sim") and in_package(i.target, LPV)
                and any(part.startswith("_") for part in [*i.target.split("."), i.name]),
                f"sim imports private names of {LPV}")


def test_cfswarm_imports_sim_only_where_a_backend_is_picked():
    assert_none(lambda i: in_package(i.module, "cfswarm") and i.module != BACKEND and in_package(i.target, "sim"),
                f"cfswarm imports sim outside {BACKEND}")


def test_the_lpv_library_imports_neither_sim_nor_the_rest_of_cfswarm():
    assert_none(lambda i: in_package(i.module, LPV) and not in_package(i.target, LPV)
                and not in_package(i.target, "firmware_params"),
                f"{LPV} imports outside itself and firmware_params")


def test_the_contract_imports_nothing_of_cfswarm_beyond_the_contract():
    assert_none(lambda i: i.module in CONTRACT and not in_package(i.target, "firmware_params") and i.target not in CONTRACT,
                "a contract module imports cfswarm or sim modules outside the contract")


def test_firmware_params_imports_neither_cfswarm_nor_sim():
    assert_none(lambda i: in_package(i.module, "firmware_params") and not in_package(i.target, "firmware_params"),
                "firmware_params imports cfswarm or sim")


def _visible_to_kernels(package: str) -> set[str]:
    """The modules whose globals the package's kernels can read: the import closure (module level) of its kernel modules."""
    compiler = f"{package}.jit"
    by_module: dict[str, set[str]] = {}
    for item in imports():
        if item.module_level:
            by_module.setdefault(item.module, set()).add(item.target)
    kernels = [module for module, targets in by_module.items() if in_package(module, package) and compiler in targets]
    seen, pending = set(), list(kernels)
    while pending:
        module = pending.pop()
        if module not in seen and module in modules():
            seen.add(module)
            pending += by_module.get(module, ())
    return seen


@pytest.mark.parametrize("package, compiler", [("sim", sim_jit._COMPILER), ("cfswarm", cfswarm_jit._COMPILER)])
def test_the_cache_key_covers_every_module_a_kernel_can_read(package, compiler):
    covered = set(compiler.sources())
    missing = sorted(module for module in _visible_to_kernels(package) if modules()[module].resolve() not in covered)
    assert len(_visible_to_kernels(package)) > 5
    assert not missing, f"{package}'s kernels read these modules, which its numba cache key leaves out: {missing}"
