"""No function in the project takes more than 12 parameters (issue 16): compiled calls take named records."""

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
PARTS = ("cfswarm", "sim", "firmware_params", "scripts", "tests", "docs")
LIMIT = 12


def parameter_counts(tree: ast.Module) -> list[tuple[int, str, int]]:
    """(line, name, parameters) of every function in tree; a method's self or cls is not counted."""
    methods = {id(item) for node in ast.walk(tree) if isinstance(node, ast.ClassDef) for item in node.body}
    counts = []
    for node in ast.walk(tree):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)):
            args = node.args
            positional = args.posonlyargs + args.args
            count = len(positional) + len(args.kwonlyargs) + (args.vararg is not None) + (args.kwarg is not None)
            if id(node) in methods and positional and positional[0].arg in ("self", "cls"):
                count -= 1
            counts.append((node.lineno, getattr(node, "name", "<lambda>"), count))
    return counts


def test_the_scan_counts_every_kind_of_parameter_and_leaves_out_self():
    tree = ast.parse("def f(a, /, b, *c, d, **e): pass\nclass K:\n    def m(self, a): pass\n")
    assert sorted(count for _, _, count in parameter_counts(tree)) == [1, 5]


def test_no_function_in_the_project_takes_more_than_twelve_parameters():
    sources = sorted(path for part in PARTS for path in (ROOT / part).rglob("*.py"))
    assert any(path.parts[-2:] == ("sim", "lockstep.py") for path in sources)  # the scan sees every package
    too_many = [
        f"{path.relative_to(ROOT)}:{line} {name} takes {count}"
        for path in sources
        for line, name, count in parameter_counts(ast.parse(path.read_text(encoding="utf-8")))
        if count > LIMIT
    ]
    assert not too_many, "; ".join(too_many)
