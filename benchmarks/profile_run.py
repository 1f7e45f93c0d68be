"""Profile of one `curvefold run reference` study, in this process: the top entries by cumulative time,
and how many Hessian evaluations, gradient-only evaluations and factorisations the run needed per
equilibrium of the physical path.

    .venv/bin/python benchmarks/profile_run.py [--quick] [--top 30] [--no-branches] [--write]

``--write`` puts the table into docs/speed.md (section ``profile-quick`` or ``profile-default``).
The numba kernel and JAX's compiled maps load from their caches (run the study once before); the
profile is of the study (`run_study`), not of the imports.
"""

from __future__ import annotations

import argparse
import cProfile
import io
import os
import pstats
import tempfile
import time
from pathlib import Path

from _common import ROOT, write_section

SPEED_DOC = ROOT / "docs" / "speed.md"


def _counting(run_options) -> tuple[dict, dict, float]:
    """Run the study with counters on Model.evaluate and factorize; returns (summary, counts, wall)."""
    from curvefold.mechanics import linalg
    from curvefold.mechanics.model import _Reduction
    from curvefold.studies.run import run_study

    counts = {"hessian evaluations": 0, "gradient evaluations": 0, "factorisations": 0}
    evaluate, factorize = _Reduction.evaluate, linalg.Factorization.__init__

    def counted_evaluate(self, state, hessian=True, dr_dlam=False):
        counts["hessian evaluations" if hessian or dr_dlam else "gradient evaluations"] += 1
        return evaluate(self, state, hessian, dr_dlam)

    def counted_factorize(self, *args, **kwargs):
        counts["factorisations"] += 1
        return factorize(self, *args, **kwargs)

    _Reduction.evaluate, linalg.Factorization.__init__ = counted_evaluate, counted_factorize
    try:
        with tempfile.TemporaryDirectory() as folder:
            started = time.perf_counter()
            summary = run_study(run_options, Path(folder) / "run")
            wall = time.perf_counter() - started
    finally:
        _Reduction.evaluate, linalg.Factorization.__init__ = evaluate, factorize
    return summary, counts, wall


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="the --quick settings")
    parser.add_argument("--no-branches", action="store_true", help="the physical path only")
    parser.add_argument("--top", type=int, default=30, help="entries of the profile to print")
    parser.add_argument("--write", action="store_true", help="write the result into docs/speed.md")
    args = parser.parse_args()

    from curvefold.studies.run_options import RunOptions

    options = RunOptions(preset="reference", quick=args.quick)
    if args.no_branches:
        options.branches = False
    _counting(RunOptions(preset="reference", quick=True, phi_max_deg=8.0))  # warm: caches, imports
    summary, counts, wall = _counting(options)  # counted, unprofiled: the wall time
    profiler = cProfile.Profile()
    profiler.enable()
    _counting(options)
    profiler.disable()
    stream = io.StringIO()
    pstats.Stats(profiler, stream=stream).sort_stats("cumulative").print_stats(args.top)
    lines = stream.getvalue().splitlines()
    start = next(i for i, line in enumerate(lines) if "ncalls" in line)
    profile = "\n".join(line.replace(str(ROOT) + "/", "") for line in lines[start:] if line.strip())
    points = summary["equilibria"]
    per_point = {k: v / points for k, v in counts.items()}
    setting = "quick" if args.quick else "default"
    load = os.getloadavg()[0]
    text = (
        f"`benchmarks/profile_run.py{' --quick' if args.quick else ''}`: study wall time {wall:.1f} s "
        f"(`run_study`, unprofiled; physical path {summary['timings']['physical_path_s']:.1f} s), "
        f"{summary['mesh']['unknowns']} unknowns, {points} equilibria on the physical path, "
        f"{len(summary['branch_catalogue'])} catalogue branches. Per path equilibrium: "
        + ", ".join(f"{v:.2f} {k}" for k, v in per_point.items())
        + f" (totals {', '.join(f'{v} {k}' for k, v in counts.items())}). Load average (1 min) at the "
        f"end: {load:.1f} on 2 cores. Top {args.top} entries of the profile by cumulative time:\n\n"
        f"```\n{profile}\n```\n"
    )
    print(text)
    if args.write:
        write_section(f"profile-{setting}", text, SPEED_DOC)


if __name__ == "__main__":
    main()
