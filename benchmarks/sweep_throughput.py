"""Sweep throughput: cases per minute with 1 and 2 local Dask workers, and a 5 × 5 (θ × R) sweep of the
physical path at the quick mesh timed from the command line.

Each case is the physical path (``--study path``) of the reference design at the quick mesh (3 mm) driven to
``--phi-max`` degrees. The throughput runs use fresh stores (nothing skipped); the persistent JAX compilation
cache is warmed by one case first, so the figures are of steady work, not of compilation.

    .venv/bin/python benchmarks/sweep_throughput.py [--cases 4] [--phi-max 110] [--grid/--no-grid]
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _common import ROOT, markdown_table, write_section

DOCS = ROOT / "docs" / "sweeps.md"


def timed_sweep(store: Path, thetas: list[float], workers: int, phi_max: float) -> float:
    from curvefold.studies.run_options import RunOptions
    from curvefold.studies.sweep import SweepSpec, run_sweep

    spec = SweepSpec(RunOptions(quick=True, phi_max_deg=phi_max), {"theta": thetas})
    t0 = time.perf_counter()
    result = run_sweep(spec, store, n_workers=workers)
    wall = time.perf_counter() - t0
    if result.progress.failed:
        raise RuntimeError(f"{result.progress.failed} cases failed in {store}")
    return wall


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=4, help="cases per throughput run")
    ap.add_argument("--phi-max", type=float, default=110.0)
    ap.add_argument(
        "--grid", action=argparse.BooleanOptionalAction, default=True, help="also the 5 × 5 sweep"
    )
    args = ap.parse_args()
    work = Path(tempfile.mkdtemp(prefix="curvefold-sweep-bench-"))
    try:
        timed_sweep(work / "warm", [65.0], 1, args.phi_max)
        thetas = [60.0 + 2.0 * k for k in range(args.cases)]
        rows = []
        for workers in (1, 2):
            wall = timed_sweep(work / f"w{workers}", thetas, workers, args.phi_max)
            rows.append([workers, args.cases, f"{wall:.1f}", f"{60.0 * args.cases / wall:.2f}"])
            print(f"{workers} worker(s): {args.cases} cases in {wall:.1f} s", flush=True)
        speedup = float(rows[0][2]) / float(rows[1][2])
        print(f"speed-up on 2 workers: {speedup:.2f}")
        text = markdown_table(["workers", "cases", "wall s", "cases / min"], rows)
        text += f"\n\nSpeed-up on 2 workers: **{speedup:.2f}×**."
        if args.grid:
            cmd = [sys.executable, "-m", "curvefold.cli", "sweep", "--vary", "theta=55:75:5", "--vary",
                   "R=40:80:10", "--quick", "--out", str(work / "grid")]  # fmt: skip
            t0 = time.perf_counter()
            subprocess.run(cmd, check=True)
            grid = time.perf_counter() - t0
            print(f"5 × 5 sweep (θ 55–75°, R 40–80 mm), quick path: {grid:.0f} s")
            text += (
                "\n\n5 × 5 sweep (θ = 55:75:5, R = 40:80:10, `--quick`, 2 workers) from the command line: "
                f"{grid:.0f} s."
            )
        print(text)
        write_section("sweep", text, DOCS, "## Throughput (`benchmarks/sweep_throughput.py`)")
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
