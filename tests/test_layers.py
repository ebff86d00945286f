"""The import graph follows the data flow: instances -> formulations -> solvers -> bench.

Every ``import`` of every module (module level and inside functions) is read
with ``ast``; an import from a later layer into an earlier one fails, and so
does a cycle between the packages.
"""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
#: folder -> (package, layer)
LAYERS = {"instances": ("rsbench.instances", 0), "formulations": ("rsbench.formulations", 1),
          "solvers": ("rsbench.solvers", 2), "bench": ("rsbench", 3)}


def _package_of(module: str) -> str:
    for pkg, _ in sorted(LAYERS.values(), key=lambda p: -len(p[0])):
        if module == pkg or module.startswith(pkg + "."):
            return pkg
    return ""


def _imports(path: Path, package: str):
    """Absolute rsbench module names imported anywhere in ``path``."""
    tree = ast.parse(path.read_text(), str(path))
    parts = package.split(".")  # the package the module is in
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                if a.name.startswith("rsbench"):
                    yield node.lineno, a.name
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = parts[: len(parts) - (node.level - 1)] if node.level > 1 else parts
                name = ".".join(base + ([node.module] if node.module else []))
            else:
                name = node.module or ""
            if name.startswith("rsbench"):
                yield node.lineno, name


def _modules():
    for folder, (pkg, layer) in LAYERS.items():
        for path in sorted((ROOT / folder).rglob("*.py")):
            rel = path.relative_to(ROOT / folder)
            if rel.parts[0] == "benchmarks":
                continue  # the pytest-benchmark files are not part of the package
            sub = ".".join((pkg, *rel.parts[:-1]))
            yield path, sub, layer


def test_no_import_from_a_later_layer():
    layer_of = {pkg: layer for pkg, layer in LAYERS.values()}
    bad = []
    for path, sub, layer in _modules():
        for line, name in _imports(path, sub):
            target = _package_of(name)
            if target and layer_of[target] > layer:
                bad.append(f"{path.relative_to(ROOT)}:{line}: imports {name} (a later layer)")
    assert not bad, "\n".join(bad)


def test_no_package_level_cycle():
    edges = {pkg: set() for pkg, _ in LAYERS.values()}
    for path, sub, _ in _modules():
        src = _package_of(sub)
        for _, name in _imports(path, sub):
            dst = _package_of(name)
            if dst and dst != src:
                edges[src].add(dst)
    seen, stack = set(), set()

    def visit(n, trail):
        assert n not in stack, f"package cycle: {' -> '.join(trail + [n])}"
        if n in seen:
            return
        seen.add(n)
        stack.add(n)
        for m in sorted(edges[n]):
            visit(m, trail + [n])
        stack.discard(n)

    for n in sorted(edges):
        visit(n, [])


def test_formulations_never_make_a_result():
    for path in (ROOT / "formulations").rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Call):
                f = node.func
                name = f.id if isinstance(f, ast.Name) else f.attr if isinstance(f, ast.Attribute) else ""
                assert name != "Result", f"{path.relative_to(ROOT)}:{node.lineno} constructs a Result"
