"""The packages' import direction: ``pcfs`` ← ``walking`` ← ``biped``, one way.

``pcfs`` (the foot) imports neither ``walking`` nor ``biped``; ``walking`` (the gait and
its controller) imports neither ``biped`` nor ``mujoco``: it is given the robot it walks
(:class:`walking.robot.RobotDescription`). Every import counts, a function's own too,
and so does one under ``if TYPE_CHECKING``.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

# Per package, the top-level modules its files must not import.
FORBIDDEN = {
    "pcfs": {"walking", "biped"},
    "walking": {"biped", "mujoco"},
    "biped": set(),
}


def imported_modules(tree: ast.AST) -> list[tuple[int, str]]:
    """Every absolute import of a module's AST: (line, top-level module name)."""
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found += [(node.lineno, alias.name.split(".")[0]) for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            found.append((node.lineno, node.module.split(".")[0]))
    return sorted(found)


def offending_imports(package: str) -> list[str]:
    """``file:line imports module`` for each import of ``package`` against the direction."""
    bad = []
    for path in sorted((ROOT / package).rglob("*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
        for line, module in imported_modules(tree):
            if module in FORBIDDEN[package]:
                bad.append(f"{path.relative_to(ROOT)}:{line} imports {module}")
    return bad


def test_imported_modules_sees_function_local_and_dotted_imports():
    """The scan itself, on a hand-written module: a function's import and a dotted one
    count; a relative import (no top-level module) does not."""
    tree = ast.parse(
        "import numpy.linalg\n"
        "def f():\n"
        "    from biped.g1 import TOES\n"
        "    import mujoco as mj\n"
        "from . import sibling\n"
    )
    assert imported_modules(tree) == [(1, "numpy"), (3, "biped"), (4, "mujoco")]


@pytest.mark.parametrize("package", sorted(FORBIDDEN))
def test_imports_go_one_way_pcfs_walking_biped(package):
    assert (ROOT / package / "__init__.py").is_file()
    bad = offending_imports(package)
    assert not bad, "imports against pcfs <- walking <- biped:\n" + "\n".join(bad)
