"""Import every module of the installed rsbench with the optional packages hidden.

Run by ``.ci/run`` on the built wheel and by ``tests/test_optional_deps.py``
on the source tree: no module may need an optional extra at import time, and
the solvers that do need one must say so, with the pip command.

Usage: python import_all.py [EXPECTED_PREFIX]   (rsbench must be found under it)
"""

from __future__ import annotations

import importlib
import pkgutil
import sys

#: top-level modules of the optional extras (ilp, qaoa, iqm, dask, gtfs, report, and test-only peers)
OPTIONAL = {"pyomo", "pyscipopt", "ortools", "qiskit", "qiskit_aer", "qiskit_optimization", "iqm", "dask",
            "distributed", "pandas", "matplotlib", "dwave"}


class _Hide:
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in OPTIONAL:
            raise ModuleNotFoundError(f"No module named {name!r} (hidden by import_all.py)", name=name)
        return None


def main(argv: list[str]) -> int:
    sys.meta_path.insert(0, _Hide())
    import rsbench

    if len(argv) > 1 and not rsbench.__file__.startswith(argv[1]):
        print(f"import_all: rsbench comes from {rsbench.__file__}, not from {argv[1]}", file=sys.stderr)
        return 1
    names = ["rsbench"]
    for pkg in ("rsbench", "rsbench.instances", "rsbench.formulations", "rsbench.solvers", "rsbench.plots"):
        mod = importlib.import_module(pkg)
        names += [f"{pkg}.{m.name}" for m in pkgutil.iter_modules(mod.__path__) if m.name != "__main__"]
    failed = []
    for name in sorted(set(names)):
        try:
            importlib.import_module(name)
        except Exception as exc:  # noqa: BLE001 - every failure is reported
            failed.append(f"{name}: {type(exc).__name__}: {exc}")
    from rsbench.instances.networks import hub_network
    from rsbench.solvers.registry import METHODS, SUBGRAPH_SOLVERS, availability

    hub_network(13)  # the package data (built-in hub matrix) is installed
    unavailable = {n: availability(n).reason for n in [*METHODS, *SUBGRAPH_SOLVERS] if not availability(n)}
    if "pip install" not in unavailable.get("ilp-scip", ""):
        failed.append(f"ilp-scip: expected unavailable with a pip command, got {unavailable.get('ilp-scip')!r}")
    benches = [n for n in names if n.rsplit(".", 1)[-1].startswith("bench_")]
    if benches:
        failed.append(f"benchmark modules shipped in the package: {', '.join(benches)}")
    for line in failed:
        print(f"import_all: {line}", file=sys.stderr)
    print(f"import_all: {len(set(names))} modules imported with {', '.join(sorted(OPTIONAL))} hidden; "
          f"unavailable: " + "; ".join(f"{n} ({r})" for n, r in sorted(unavailable.items())))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
