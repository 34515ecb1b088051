"""The numba cache key covers every module of a package and of what it depends on, with no list kept by hand."""

from __future__ import annotations

from pathlib import Path

import pytest

from cfswarm.jit import Compiler


@pytest.fixture
def package(tmp_path: Path) -> Path:
    root = tmp_path / "pkg"
    (root / "sub").mkdir(parents=True)
    (root / "__init__.py").write_text("")
    (root / "kernels.py").write_text("A = 1\n")
    (root / "sub" / "inner.py").write_text("B = 2\n")
    return root


def key(root: Path, depends_on: list[Path] = ()) -> str:
    return Compiler(root, depends_on).cache_dir.name


def test_editing_a_module_in_a_subpackage_changes_the_key(package):
    before = key(package)
    (package / "sub" / "inner.py").write_text("B = 3\n")
    assert key(package) != before


def test_a_new_module_changes_the_key(package):
    before = key(package)
    (package / "sub" / "new_kernels.py").write_text("")
    assert key(package) != before


def test_moving_a_module_changes_the_key(package):
    before = key(package)
    (package / "sub" / "inner.py").rename(package / "inner.py")
    assert key(package) != before


def test_a_dependency_package_is_part_of_the_key(package, tmp_path):
    constants = tmp_path / "constants"
    constants.mkdir()
    (constants / "codes.py").write_text("CODE = 1\n")
    before = key(package, [constants])
    (constants / "codes.py").write_text("CODE = 2\n")
    assert key(package, [constants]) != before


def test_files_that_are_not_python_leave_the_key_alone(package):
    before = key(package)
    (package / "notes.txt").write_text("not code")
    assert key(package) == before


def test_the_key_is_the_same_for_the_same_sources(package):
    assert key(package) == key(package)
