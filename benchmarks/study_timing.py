"""Wall time of `curvefold run reference`, by phase, at the quick and the default settings.

Each setting runs in a fresh process (JAX's compilation cache as a user has it) into a temporary folder
and prints: mesh unknowns, path equilibria, snaps, catalogue branches and points, the time of the
physical path and of the folded state + catalogue, the total wall time and the peak resident memory.

    .venv/bin/python benchmarks/study_timing.py [--settings quick,default]
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

SETTINGS = {"quick": ["--quick"], "default": [], "default-no-branches": ["--no-branches"]}


def run(setting: str) -> dict:
    with tempfile.TemporaryDirectory() as folder:
        started = time.perf_counter()
        subprocess.run(
            [sys.executable, "-m", "curvefold.cli", "run", "reference", *SETTINGS[setting], "--out", folder],
            check=True,
            capture_output=True,
        )
        wall = time.perf_counter() - started
        summary = json.loads((Path(folder) / "summary.json").read_text())
    peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
    catalogue = summary["branch_catalogue"]
    return {
        "setting": setting,
        "unknowns": summary["mesh"]["unknowns"],
        "equilibria": summary["equilibria"],
        "snaps": len(summary["jumps"]),
        "branches": len(catalogue),
        "branch points": sum(b["points"] for b in catalogue),
        "path [s]": round(summary["timings"]["physical_path_s"], 1),
        "folded + catalogue [s]": round(summary["timings"]["folded_state_and_branches_s"], 1),
        "wall [s]": round(wall, 1),
        "peak RSS [MB]": round(peak),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--settings", default="quick,default")
    args = parser.parse_args()
    rows = [run(s) for s in args.settings.split(",")]
    keys = list(rows[0])
    print("| " + " | ".join(keys) + " |")
    print("|" + "---|" * len(keys))
    for row in rows:
        print("| " + " | ".join(str(row[k]) for k in keys) + " |")


if __name__ == "__main__":
    main()
