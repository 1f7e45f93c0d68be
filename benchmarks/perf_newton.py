"""Cost of one Newton iteration, by part, on square plates from ~1k to ~100k unknowns.

A square plate (side 100 mm, t = 1, E = 1500, ν = 0.4) clamped on one edge, under a transverse edge load on
the opposite edge, evaluated at a deformed state (two Newton steps of the full load first). Per iteration:
element energies, element gradients + Hessians (the kernel :func:`curvefold.mechanics.element.backend`
selects: numba by default, ``CURVEFOLD_KERNEL=jax`` for the JAX kernels), assembly into the reduced CSR
matrix, factorisation, solve; then the ratio of one full iteration (evaluation with Hessian + factorisation +
solve: Newton evaluates the full step with its Hessian at once, the next iteration's, and evaluates without
it only the shorter steps of a backtracking line search) to one factorisation. Peak memory is the
process's maximum resident set size. The kernels' first-call time is measured once, in a fresh process
with JAX's persistent compilation cache off (for numba: the load from numba's cache; its cold compile time
is in ``perf_element.py``).

    .venv/bin/python benchmarks/perf_newton.py [--sizes 13,29,58,92,130] [--repeat 3]
"""

from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import time

import numpy as np

from _common import markdown_table
from perf_element import write_perf_part


def compile_times() -> dict[str, float]:
    """First-call time of each element kernel in a fresh process without JAX's cache (JAX: trace +
    compile; numba: load from its cache)."""
    code = r"""
import time, numpy as np
from curvefold.mechanics import element, meshes, Shell
V, F = meshes.rectangle(1.0, 1.0, 4, 4)
sh = Shell(V, F, 0.1)
u = sh.element_unknowns(V, np.zeros(sh.n_edges)); P = sh.params()
for k in ("energies", "grad", "grad_hess"):
    t = time.perf_counter(); element.evaluate(k, u, P, 0.1, 1.0, 1.0); print(k, time.perf_counter() - t)
"""
    env = dict(os.environ, CURVEFOLD_JAX_CACHE="0")
    out = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True
    ).stdout
    return {line.split()[0]: float(line.split()[1]) for line in out.strip().splitlines()}


def plate(n: int):
    from curvefold.mechanics import Material, Model, Shell, meshes

    V, F = meshes.rectangle(100.0, 100.0, n, n)
    model = Model(Shell(V, F, 1.0, Material(1500.0, 0.4)))
    model.clamp(vertices=np.flatnonzero(np.isclose(V[:, 0], 0.0)))
    model.add_edge_load([0.0, 0.0, 0.05], vertices=np.flatnonzero(np.isclose(V[:, 0], 100.0)))
    return model


def measure(n: int, repeat: int) -> dict[str, float]:
    from curvefold.mechanics import NewtonOptions, element, factorize, newton

    model = plate(n)
    t0 = time.perf_counter()
    red = model.reduction
    setup = time.perf_counter() - t0
    start = model.initial_state()
    start.lam = 1.0
    st = newton(model, start, NewtonOptions(max_iter=2)).state  # a deformed state (two Newton steps in)
    z = red.full(st)
    u = z[red.E]
    consts = model.shell._consts()
    best: dict[str, float] = {}

    def keep(key, t):
        best[key] = min(best.get(key, np.inf), t)

    for _ in range(repeat):
        t = time.perf_counter()
        element.evaluate("energies", u, red.params, *consts)
        keep("energies", time.perf_counter() - t)
        t = time.perf_counter()
        element.evaluate("grad", u, red.params, *consts)
        keep("gradients", time.perf_counter() - t)
        t = time.perf_counter()
        element.evaluate("grad_hess", u, red.params, *consts)
        keep("grad_hess", time.perf_counter() - t)
        t = time.perf_counter()
        ev = model.evaluate(st, hessian=True)
        keep("evaluate", time.perf_counter() - t)
        keep("grad_hess_in_evaluate", ev.timings["elements"])
        keep("assembly", ev.timings["assembly"])
        t = time.perf_counter()
        fac = factorize(ev.hessian)
        keep("factorize", time.perf_counter() - t)
        t = time.perf_counter()
        fac.solve(ev.residual)
        keep("solve", time.perf_counter() - t)
    best["iteration"] = best["evaluate"] + best["factorize"] + best["solve"]
    best["unknowns"] = model.n_unknowns
    best["faces"] = model.shell.n_faces
    best["nnz"] = ev.hessian.nnz
    best["setup"] = setup
    best["peak_rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    return best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="13,29,58,92,130", help="n for n × n quads")
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    from curvefold.mechanics import element

    kernel = element.backend()
    comp = compile_times()
    print(f"{kernel} first call (fresh process, no JAX cache):", {k: f"{v:.2f} s" for k, v in comp.items()})
    rows = []
    for n in (int(s) for s in args.sizes.split(",")):
        r = measure(n, args.repeat)
        row = [
            int(r["unknowns"]),
            int(r["faces"]),
            int(r["nnz"]),
            r["energies"],
            r["grad_hess"],
            r["assembly"],
            r["factorize"],
            r["solve"],
            r["iteration"],
            f"{r['iteration'] / r['factorize']:.2f}",
            f"{r['peak_rss_mb']:.0f}",
        ]
        rows.append(row)
        print(
            dict(
                zip(
                    [
                        "unknowns",
                        "faces",
                        "nnz",
                        "energies s",
                        "grad+hess s",
                        "assembly s",
                        "factorize s",
                        "solve s",
                        "iteration s",
                        "iter/fact",
                        "peak RSS MB",
                    ],
                    row,
                    strict=True,
                )
            ),
            flush=True,
        )
    header = [
        "unknowns",
        "faces",
        "nnz(H)",
        "energies s",
        "grad+Hess s",
        "assembly s",
        "factorise s",
        "solve s",
        "iteration s",
        "iteration / factorisation",
        "peak RSS MB",
    ]
    md = markdown_table(header, rows)
    print(md)
    from curvefold.mechanics.linalg import default_backend

    first = (
        "JAX trace + compile in a fresh process without the persistent cache"
        if kernel == "jax"
        else "numba kernel's first call in a fresh process (load from numba's cache)"
    )
    write_perf_part(
        "newton",
        "### Cost of a Newton iteration\n\n"
        f"`benchmarks/perf_newton.py`, 2 cores, element kernel: {kernel}, factorisation: "
        f"{default_backend()}. One iteration = evaluation "
        "with the Hessian (element energies, element gradients + Hessians, assembly and reduction), "
        f"factorisation and solve (Newton evaluates its full step with the Hessian at once; a shorter "
        f"line-search step costs one more evaluation of energy and gradient). {first}: energies "
        f"{comp['energies']:.2f} s, gradient {comp['grad']:.2f} s, gradient + Hessian "
        f"{comp['grad_hess']:.2f} s. Load average (1 min) at the end: {os.getloadavg()[0]:.1f} "
        f"(shared machine).\n\n{md}",
    )


if __name__ == "__main__":
    main()
