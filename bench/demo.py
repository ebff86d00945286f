"""``make demo``: the main job on the built-in default instance (grown by later issues)."""

from __future__ import annotations

import sys


def sweep_and_report(root=None, workers: int = 2) -> int:
    """The demo sweep (``reports/demo/sweep.toml``) run afresh, then its report in ``reports/demo/``."""
    from pathlib import Path

    from .report import build_report
    from .sweep import load_config, run_sweep

    root = Path(root) if root else Path(__file__).resolve().parent.parent
    out = root / "reports" / "demo"
    results = out / "results.jsonl"
    results.unlink(missing_ok=True)  # a demo shows this code's numbers, not a resumed old run
    cfg = load_config(out / "sweep.toml")
    print(f"rsbench demo: sweep of {len(cfg.runs)} runs ({workers} workers) -> {results}", flush=True)
    s = run_sweep(cfg, results, workers=workers)
    readme = build_report(results, out, title="rsbench demo report",
                          command=f"rsbench sweep reports/demo/sweep.toml --out {results.relative_to(root)} "
                                  f"--workers {workers} && rsbench report {results.relative_to(root)} "
                                  f"--out reports/demo/")
    print(f"rsbench demo: {s.ran} runs in {s.seconds:.0f} s ({s.errors} errors, {s.unavailable} unavailable); "
          f"report in {readme}")
    return 0


def main() -> int:
    print("rsbench demo: not assembled yet")
    sweep_and_report()
    return 0


if __name__ == "__main__":
    sys.exit(main())
