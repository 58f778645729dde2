"""The layer order of cmsim (cmsim/_layers.py), enforced on every import of every module.

The imports are read with :mod:`ast` (no module is imported): absolute ``import cmsim.x`` /
``from cmsim.x import y`` and relative ``from ..x import y``, at any depth (inside functions,
``if TYPE_CHECKING:`` blocks, ``try`` blocks).
"""

from __future__ import annotations

import ast
from dataclasses import dataclass
from pathlib import Path

import pytest

from cmsim._layers import LAYERS, PHYSICS

PACKAGE_ROOT = Path(__file__).resolve().parent.parent / "cmsim"
ABOVE_PHYSICS = ("io", "engine", "studies", "thresholds", "plots", "cli", "bench")


@dataclass(frozen=True)
class Violation:
    module: str
    line: int
    imported: str
    reason: str

    def __str__(self) -> str:
        return f"{self.module} (line {self.line}) imports {self.imported}: {self.reason}"


def module_name(path: Path, root: Path) -> tuple[str, bool]:
    """Dotted name of the module at ``path`` under the package folder ``root``, and whether it is a package."""
    parts = list(path.relative_to(root.parent).with_suffix("").parts)
    is_package = parts[-1] == "__init__"
    if is_package:
        parts = parts[:-1]
    return ".".join(parts), is_package


def imports_of(path: Path, root: Path) -> list[tuple[int, str]]:
    """(line, dotted target) of every import of the package ``root`` in the module at ``path``.

    ``from a import b`` targets ``a.b`` when ``a/b`` is a module or package of ``root``, else ``a``.
    """
    name, is_package = module_name(path, root)
    package = name if is_package else name.rpartition(".")[0]
    top = root.name
    found: list[tuple[int, str]] = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), filename=str(path))):
        if isinstance(node, ast.Import):
            found += [(node.lineno, alias.name) for alias in node.names if alias.name.split(".")[0] == top]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if target.split(".")[0] != top:
                continue
            for alias in node.names:
                sub = f"{target}.{alias.name}"
                folder = root.parent.joinpath(*sub.split("."))
                found.append((node.lineno, sub if folder.with_suffix(".py").is_file() or folder.is_dir() else target))
    return list(dict.fromkeys(found))


def unit_of(dotted: str) -> str:
    """The layer unit of a dotted module name: its sub-package or top-level module, or the package itself."""
    parts = dotted.split(".")
    return parts[1] if len(parts) > 1 else parts[0]


def check_layers(root: Path, layers=LAYERS, physics=PHYSICS) -> tuple[list[Violation], list[str]]:
    """The imports of the package at ``root`` against ``layers``; and the units no layer names."""
    rank = {unit: i for i, layer in enumerate(layers) for unit in layer}
    violations: list[Violation] = []
    unplaced: set[str] = set()
    for path in sorted(root.rglob("*.py")):
        module, _ = module_name(path, root)
        source = unit_of(module)
        if source not in rank:
            unplaced.add(source)
            continue
        for line, target in imports_of(path, root):
            unit = unit_of(target)
            if unit == source:
                continue
            if unit not in rank:
                unplaced.add(unit)
                continue
            if source in physics and unit in ABOVE_PHYSICS:
                violations.append(Violation(module, line, target, f"physics ({source}) imports {unit}"))
            elif rank[unit] > rank[source]:
                violations.append(Violation(module, line, target, f"{source} is below {unit} in the layer order"))
            elif rank[unit] == rank[source]:
                violations.append(Violation(module, line, target, f"{source} and {unit} share a layer"))
    return violations, sorted(unplaced)


def test_every_import_follows_the_layer_order() -> None:
    violations, unplaced = check_layers(PACKAGE_ROOT)
    assert not unplaced, f"units in no layer of cmsim/_layers.py: {unplaced}"
    assert not violations, "imports against the layer order:\n" + "\n".join(map(str, violations))


def test_layers_name_each_unit_once_and_physics_below_the_rest() -> None:
    units = [unit for layer in LAYERS for unit in layer]
    assert len(units) == len(set(units))
    rank = {unit: i for i, layer in enumerate(LAYERS) for unit in layer}
    assert set(PHYSICS) <= set(units)
    assert max(rank[u] for u in PHYSICS) < min(rank[u] for u in ABOVE_PHYSICS)
    on_disk = {unit_of(module_name(p, PACKAGE_ROOT)[0]) for p in PACKAGE_ROOT.rglob("*.py")}
    assert on_disk <= set(units)


def test_every_sub_package_has_an_init() -> None:
    folders = {p.parent for p in PACKAGE_ROOT.rglob("*.py")}
    assert [f for f in sorted(folders) if not (f / "__init__.py").is_file()] == []


# -- the checker itself, on a package written for the test -------------------------------------------------------

TOY_LAYERS = (("pkg",), ("errors",), ("geometry",), ("dynamics",), ("io",), ("engine",), ("cli",))
TOY_PHYSICS = ("geometry", "dynamics")


def _toy_package(tmp_path: Path, files: dict[str, str]) -> Path:
    root = tmp_path / "pkg"
    for rel, text in {
        "__init__.py": "",
        "errors.py": "",
        "geometry/__init__.py": "",
        "geometry/shape.py": "",
        "dynamics/__init__.py": "",
        "io/__init__.py": "",
        "io/cache.py": "",
        "engine/__init__.py": "",
        "cli.py": "",
        **files,
    }.items():
        path = root / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8")
    return root


def _check_toy(tmp_path: Path, files: dict[str, str]) -> list[Violation]:
    violations, unplaced = check_layers(_toy_package(tmp_path, files), TOY_LAYERS, TOY_PHYSICS)
    assert unplaced == []
    return violations


@pytest.mark.parametrize(
    "text",
    [
        "from ..io.cache import read\n",
        "from ..io import cache\n",
        "from pkg.io.cache import read\n",
        "import pkg.io.cache\n",
        "def f():\n    from ..io import cache\n    return cache\n",
        "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from pkg.io.cache import Table\n",
        "try:\n    import pkg.engine\nexcept ImportError:\n    pass\n",
    ],
)
def test_checker_reports_a_physics_module_importing_the_disk(tmp_path: Path, text: str) -> None:
    violations = _check_toy(tmp_path, {"dynamics/run.py": text})
    assert len(violations) == 1
    found = violations[0]
    assert found.module == "pkg.dynamics.run"
    assert found.imported.split(".")[1] in ("io", "engine")
    assert "physics (dynamics)" in found.reason
    assert "pkg.dynamics.run" in str(found) and found.imported in str(found)


def test_checker_reports_a_lower_physics_package_importing_a_higher_one(tmp_path: Path) -> None:
    violations = _check_toy(tmp_path, {"geometry/shape.py": "from ..dynamics import run\n", "dynamics/run.py": ""})
    assert [(v.module, v.imported) for v in violations] == [("pkg.geometry.shape", "pkg.dynamics.run")]
    assert "geometry is below dynamics" in violations[0].reason


def test_checker_reports_io_importing_engine_and_a_shared_layer(tmp_path: Path) -> None:
    layers = (("pkg",), ("errors",), ("geometry", "dynamics"), ("io",), ("engine",), ("cli",))
    root = _toy_package(
        tmp_path, {"io/cache.py": "from ..engine import x\n", "dynamics/run.py": "from ..geometry import shape\n"}
    )
    violations, _ = check_layers(root, layers, TOY_PHYSICS)
    assert sorted(v.imported for v in violations) == ["pkg.engine", "pkg.geometry.shape"]


def test_checker_passes_imports_that_go_down(tmp_path: Path) -> None:
    files = {
        "dynamics/run.py": "from ..geometry.shape import x\nfrom .. import errors\nfrom . import run\nimport numpy\n",
        "io/cache.py": "from pkg.dynamics import run\nfrom ..errors import E\nfrom pkg import __version__\n",
        "cli.py": "def main():\n    from .engine import x\n    import pkg.io.cache\n",
    }
    assert _check_toy(tmp_path, files) == []


def test_checker_names_a_unit_that_has_no_layer(tmp_path: Path) -> None:
    root = _toy_package(tmp_path, {"extra.py": "from .errors import E\n"})
    _, unplaced = check_layers(root, TOY_LAYERS, TOY_PHYSICS)
    assert unplaced == ["extra"]
