"""Side by side with a peer shell code: Kratos Multiphysics 10.3.0 corotational shells vs curvefold.

Cases: (a) cantilever under end shear (Sze, Liu & Lo 2004, 3.1) and (c) slit annular plate (3.3), at about the
same number of unknowns. Prints, for each code and mesh, the tip displacements against the published table
(Abaqus S4R) at a few load levels and at full load, the largest error over all tabulated levels, the wall time
of the load path, and the ratios curvefold / Kratos. Writes nothing.

Kratos is not a dependency of curvefold; install it in a separate environment (not in .venv):

    python3 -m venv /tmp/kvenv && /tmp/kvenv/bin/pip install -e . && /tmp/kvenv/bin/pip install \\
        KratosMultiphysics==10.3.0 KratosStructuralMechanicsApplication==10.3.0 \\
        KratosLinearSolversApplication==10.3.0
    /tmp/kvenv/bin/python benchmarks/peer_kratos.py [--case a|c|both] [--threads 1] [--substeps 1]

Kratos set-up (pure Python, no .mdpa / project parameters): one ModelPart, nodes, elements
ShellThinElementCorotational3D4N (quads) / ShellThinElementCorotational3D3N (triangles, each quad split
along its diagonal (0, 2)) / ShellThickElementCorotational3D4N, LinearElasticPlaneStress2DLaw, DOFs
DISPLACEMENT and ROTATION, clamped nodes fixed in all six, the edge load as PointLoadCondition3D1N with
trapezoidal nodal weights (dead, along z), ResidualBasedNewtonRaphsonStrategy with the incremental-update
static scheme, block builder, Eigen SparseLU, residual criterion (relative 1e-8), one solution step per
tabulated load level (or --substeps).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

REFERENCE = Path(__file__).resolve().parent / "reference"


def _table(name: str) -> tuple[dict, dict[float, dict[str, float]]]:
    ref = json.loads((REFERENCE / name).read_text())
    out: dict[float, dict[str, float]] = {}
    for row in ref["table"]:
        if row.get("point", "tip") != "tip":
            key = "WA" if row["point"].startswith("A") else "WB"
        else:
            key = "U" if row["component"].startswith("-U") else "W"
        out.setdefault(round(row["load_fraction"], 6), {})[key] = row["value"]
    return ref, out


# --------------------------------------------------------------------------------------------- Kratos side


def kratos_path(
    km, sma, nodes, cells, element, clamped, loaded, weights, force, lams, substeps, probes, verbose=False
):
    """Solve the load path with Kratos. ``nodes`` (n, 3); ``cells`` rows of 4 node indices (quads, split in
    two triangles for a 3N element); ``clamped`` node indices fixed in all six DOFs; ``loaded`` node indices
    with ``weights`` × ``force`` (3,) × λ as point loads; ``probes(get) -> dict`` with ``get(i, comp)`` the
    displacement of node i. Returns (rows {λ: probes}, unknowns, set-up s, load path s, iterations, all
    converged)."""
    from KratosMultiphysics.python_linear_solver_factory import ConstructSolver

    t0 = time.perf_counter()
    model = km.Model()
    mp = model.CreateModelPart("shell")
    for var in (km.DISPLACEMENT, km.REACTION, km.ROTATION, km.REACTION_MOMENT, km.VOLUME_ACCELERATION):
        mp.AddNodalSolutionStepVariable(var)
    mp.AddNodalSolutionStepVariable(sma.POINT_LOAD)
    mp.SetBufferSize(2)
    prop = mp.GetProperties()[1]
    prop.SetValue(km.YOUNG_MODULUS, force["E"])
    prop.SetValue(km.POISSON_RATIO, force["nu"])
    prop.SetValue(km.THICKNESS, force["t"])
    prop.SetValue(km.DENSITY, 1.0)
    prop.SetValue(km.CONSTITUTIVE_LAW, sma.LinearElasticPlaneStress2DLaw())
    for i, x in enumerate(nodes):
        mp.CreateNewNode(i + 1, float(x[0]), float(x[1]), float(x[2]))
    eid = 1
    for c in cells:
        ids = [int(k) + 1 for k in c]
        if element.endswith("4N"):
            mp.CreateNewElement(element, eid, ids, prop)
            eid += 1
        else:
            mp.CreateNewElement(element, eid, [ids[0], ids[1], ids[2]], prop)
            mp.CreateNewElement(element, eid + 1, [ids[0], ids[2], ids[3]], prop)
            eid += 2
    comps = "XYZ"
    for c in comps:
        km.VariableUtils().AddDof(getattr(km, f"DISPLACEMENT_{c}"), getattr(km, f"REACTION_{c}"), mp)
        km.VariableUtils().AddDof(getattr(km, f"ROTATION_{c}"), getattr(km, f"REACTION_MOMENT_{c}"), mp)
    for i in clamped:
        node = mp.Nodes[int(i) + 1]
        for c in comps:
            node.Fix(getattr(km, f"DISPLACEMENT_{c}"))
            node.Fix(getattr(km, f"ROTATION_{c}"))
    conditions = []
    for k, (i, w) in enumerate(zip(loaded, weights, strict=True)):
        conditions.append((mp.CreateNewCondition("PointLoadCondition3D1N", k + 1, [int(i) + 1], prop), w))
    linear_solver = ConstructSolver(km.Parameters('{"solver_type": "sparse_lu"}'))
    builder = km.ResidualBasedBlockBuilderAndSolver(linear_solver)
    scheme = km.ResidualBasedIncrementalUpdateStaticScheme()
    criterion = km.ResidualCriteria(force.get("tol", 1e-8), 1e-12)
    criterion.SetEchoLevel(1 if verbose else 0)
    strategy = km.ResidualBasedNewtonRaphsonStrategy(mp, scheme, criterion, builder, 50, False, False, True)
    strategy.SetEchoLevel(0)
    strategy.Check()
    setup = time.perf_counter() - t0
    n_unknowns = 6 * (len(nodes) - len(clamped))

    def get(i, comp):
        return mp.Nodes[int(i) + 1].GetSolutionStepValue(getattr(km, f"DISPLACEMENT_{comp.upper()}"))

    rows, iterations, converged, lam_prev, step = {}, 0, True, 0.0, 0
    t0 = time.perf_counter()
    for lam_target in lams:
        for s in range(1, substeps + 1):
            lam = lam_prev + (lam_target - lam_prev) * s / substeps
            step += 1
            mp.CloneTimeStep(float(step))
            for cond, w in conditions:
                cond.SetValue(sma.POINT_LOAD, km.Vector([float(lam * w * f) for f in force["vector"]]))
            strategy.Solve()
            iterations += mp.ProcessInfo[km.NL_ITERATION_NUMBER]
            ok = bool(strategy.IsConverged())
            converged &= ok
            if verbose:
                print(f"  Kratos λ = {lam:.4f}: {mp.ProcessInfo[km.NL_ITERATION_NUMBER]} it, converged {ok}")
        lam_prev = lam_target
        rows[round(lam_target, 6)] = probes(get)
    return rows, n_unknowns, setup, time.perf_counter() - t0, iterations, converged


def grid_cells(n1: int, n2: int) -> np.ndarray:
    """Quads of an (n1+1) × (n2+1) node grid, node (i, j) = i·(n2+1) + j, counter-clockwise in (i, j)."""
    i, j = np.meshgrid(np.arange(n1), np.arange(n2), indexing="ij")
    a = (i * (n2 + 1) + j).ravel()
    return np.column_stack([a, a + n2 + 1, a + n2 + 2, a + 1])


def trapezoid(n: int) -> np.ndarray:
    """Nodal weights of a uniform line load on n equal segments (sum = 1)."""
    w = np.ones(n + 1)
    w[[0, -1]] = 0.5
    return w / n


# ------------------------------------------------------------------------------------------- curvefold side


def curvefold_cantilever(ref, lams, nx, ny):
    from curvefold.mechanics import Material, Model, Probe, Shell, load_control, meshes

    g, mat = ref["geometry"], ref["material"]
    t0 = time.perf_counter()
    V, F = meshes.rectangle(g["L"], g["b"], nx, ny, "right")
    model = Model(Shell(V, F, ref["thickness"], Material(mat["E"], mat["nu"])))
    model.clamp(vertices=np.flatnonzero(np.isclose(V[:, 0], 0.0)))
    tip = np.flatnonzero(np.isclose(V[:, 0], g["L"]))
    model.add_edge_load([0.0, 0.0, ref["load"]["Pmax"] / g["b"]], vertices=tip)
    probes = [Probe(f"{c}{v}", vertex=int(v), component=c) for v in tip for c in "xz"]
    setup = time.perf_counter() - t0
    t0 = time.perf_counter()
    path = load_control(model, lams, probes)
    elapsed = time.perf_counter() - t0
    rows = {
        round(p.lam, 6): {
            "U": -float(np.mean([p.probes[f"x{v}"] for v in tip])),
            "W": float(np.mean([p.probes[f"z{v}"] for v in tip])),
        }
        for p in path.points[1:]
    }
    its = sum(p.iterations for p in path.points[1:])
    return rows, model.n_unknowns, setup, elapsed, its, True


def curvefold_annulus(ref, lams, nr, nt):
    from curvefold.mechanics import Material, Model, Probe, Shell, load_control, meshes

    g = ref["geometry"]
    t0 = time.perf_counter()
    V, F = meshes.annulus(g["R_inner"], g["R_outer"], nr, nt, pattern="right")
    material = Material(ref["material"]["E"], ref["material"]["nu"])
    model = Model(Shell(V, F, ref["thickness"], material, allow_coincident_vertices=True))  # the slit
    loaded = np.arange(nt * (nr + 1), (nt + 1) * (nr + 1))
    model.clamp(vertices=np.arange(nr + 1)).add_edge_load([0.0, 0.0, ref["load"]["q_max"]], vertices=loaded)
    r = np.hypot(V[loaded, 0], V[loaded, 1])
    A, B = int(loaded[np.argmin(r)]), int(loaded[np.argmax(r)])
    probes = [Probe("WA", vertex=A, component="z"), Probe("WB", vertex=B, component="z")]
    setup = time.perf_counter() - t0
    t0 = time.perf_counter()
    path = load_control(model, lams, probes)
    elapsed = time.perf_counter() - t0
    rows = {round(p.lam, 6): {"WA": p.probes["WA"], "WB": p.probes["WB"]} for p in path.points[1:]}
    its = sum(p.iterations for p in path.points[1:])
    return rows, model.n_unknowns, setup, elapsed, its, True


# ---------------------------------------------------------------------------------------------- reporting


def report(title, table, keys, runs, show_levels):
    """Print one case: per run the errors at ``show_levels`` and full load, the worst error, the times; then
    the ratios of every Kratos run to the curvefold run(s)."""
    print(f"\n=== {title} ===")
    ref_full = table[1.0]
    print("reference at full load (Sze, Abaqus S4R): " + ", ".join(f"{k} = {ref_full[k]}" for k in keys))
    hdr = f"{'code':<10}{'element / mesh':<34}{'unknowns':>9}"
    for k in keys:
        hdr += f"{k + '(1.0)':>11}{'err%':>8}"
    hdr += "".join(f"{'err%@' + str(lv):>11}" for lv in show_levels)
    hdr += f"{'max≥0.1%':>10}{'iters':>7}{'setup s':>9}{'path s':>8}{'conv':>6}"
    print(hdr)
    summary = []
    for code, label, (rows, n, setup, elapsed, its, conv) in runs:
        errs = {lv: max(abs(rows[lv][k] / table[lv][k] - 1) for k in keys) for lv in rows if lv in table}
        worst = max(e for lv, e in errs.items() if lv >= 0.1 - 1e-9)
        line = f"{code:<10}{label:<34}{n:>9}"
        for k in keys:
            line += f"{rows[1.0][k]:>11.4f}{100 * (rows[1.0][k] / ref_full[k] - 1):>+8.2f}"
        line += "".join(f"{100 * errs[round(lv, 6)]:>11.2f}" for lv in show_levels)
        line += f"{100 * worst:>10.2f}{its:>7}{setup:>9.2f}{elapsed:>8.2f}{'yes' if conv else 'NO':>6}"
        print(line)
        summary.append((code, label, n, rows, worst, elapsed))
    print(
        "(err%@λ: the larger |error| of the components at that level; max≥0.1: over the tabulated levels "
        "λ ≥ 0.1, below which the table's 3 decimals are worth ±1-2 %)"
    )
    cf = [s for s in summary if s[0] == "curvefold"]
    kr = [s for s in summary if s[0] == "Kratos"]
    for k in kr:
        for c in [min(cf, key=lambda c: abs(c[2] - k[2]))] if cf else []:
            e_ratio = c[4] / k[4] if k[4] > 0 else float("inf")
            print(
                f"ratio curvefold [{c[1]}, {c[2]}] / Kratos [{k[1]}, {k[2]}]: unknowns {c[2] / k[2]:.2f}, "
                f"max err (λ ≥ 0.1) {e_ratio:.2f}, path wall time {c[5] / k[5]:.2f}"
            )
    # at equal accuracy: the cheapest curvefold run at most as far from the table as each Kratos run
    for k in kr:
        good = [c for c in cf if c[4] <= k[4]]
        if not good:
            print(f"equal error: no curvefold run is within Kratos [{k[1]}]'s {100 * k[4]:.2f} %")
            continue
        c = min(good, key=lambda c: c[5])
        print(
            f"equal error: curvefold [{c[1]}, {c[2]} unknowns, {100 * c[4]:.2f} %] / Kratos [{k[1]}, {k[2]} "
            f"unknowns, {100 * k[4]:.2f} %]: path wall time {c[5] / k[5]:.2f}"
        )


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", default="a", choices=("a", "c", "both"))
    ap.add_argument("--threads", type=int, default=1, help="Kratos OpenMP threads (default 1, see the docs)")
    ap.add_argument("--substeps", type=int, default=1, help="Kratos solution steps per tabulated load level")
    ap.add_argument("--annulus-mesh", default="10x80", help="radial x around, both codes (Sze: 10x80)")
    ap.add_argument(
        "--curvefold-meshes",
        default="16x1,32x2,40x3,48x3,64x4",
        help="cantilever meshes for curvefold, NXxNY (each rectangle cut into two triangles)",
    )
    ap.add_argument("--tol", type=float, default=1e-8, help="Kratos relative residual tolerance")
    ap.add_argument("--verbose", action="store_true", help="Kratos: iterations per step")
    ap.add_argument("--no-curvefold", action="store_true", help="run Kratos only")
    args = ap.parse_args()
    try:
        import KratosMultiphysics as km  # noqa: N813
        import KratosMultiphysics.LinearSolversApplication  # registers sparse_lu
        import KratosMultiphysics.StructuralMechanicsApplication as sma  # noqa: N813
    except ImportError as exc:
        print(
            f"Kratos Multiphysics is not importable here ({exc}); nothing to compare. Install it in a "
            "separate venv: pip install KratosMultiphysics==10.3.0 "
            "KratosStructuralMechanicsApplication==10.3.0 KratosLinearSolversApplication==10.3.0"
        )
        return 0
    km.Logger.GetDefaultOutput().SetSeverity(km.Logger.Severity.WARNING)
    km.ParallelUtilities.SetNumThreads(args.threads)
    print(
        f"Kratos {km.KratosGlobals.Kernel.Version()}, {km.ParallelUtilities.GetNumThreads()} OpenMP thread(s)"
    )

    if args.case in ("a", "both"):
        ref, table = _table("a_cantilever_end_shear.json")
        g, mat = ref["geometry"], ref["material"]
        L, b = g["L"], g["b"]
        lams = sorted(k for k in table if k > 0)
        prm = {
            "E": mat["E"],
            "nu": mat["nu"],
            "t": ref["thickness"],
            "vector": [0.0, 0.0, ref["load"]["Pmax"]],
        }
        runs = []
        for element, nx, ny in (
            ("ShellThinElementCorotational3D4N", 16, 1),
            ("ShellThinElementCorotational3D4N", 28, 2),
            ("ShellThickElementCorotational3D4N", 28, 2),
            ("ShellThinElementCorotational3D3N", 28, 2),
        ):
            i, j = np.meshgrid(np.arange(nx + 1), np.arange(ny + 1), indexing="ij")
            nodes = np.column_stack([L * i.ravel() / nx, b * j.ravel() / ny, np.zeros(i.size)])
            tip = np.arange(nx * (ny + 1), (nx + 1) * (ny + 1))

            def probes(get, tip=tip):
                return {
                    "U": -float(np.mean([get(k, "x") for k in tip])),
                    "W": float(np.mean([get(k, "z") for k in tip])),
                }

            res = kratos_path(
                km,
                sma,
                nodes,
                grid_cells(nx, ny),
                element,
                np.arange(ny + 1),
                tip,
                trapezoid(ny),
                prm,
                lams,
                args.substeps,
                probes,
            )
            short = element.replace("ShellThinElementCorotational3D", "thin ").replace(
                "ShellThickElementCorotational3D", "thick "
            )
            runs.append(("Kratos", f"{short} {nx}x{ny}", res))
        if not args.no_curvefold:
            t0 = time.perf_counter()
            curvefold_cantilever(ref, lams[:2], 4, 1)  # warm-up: JAX tracing / compilation, not timed below
            print(f"curvefold warm-up (JAX trace + compile, 4x1, 2 levels): {time.perf_counter() - t0:.1f} s")
            for nx, ny in (tuple(int(v) for v in m.split("x")) for m in args.curvefold_meshes.split(",")):
                runs.append(("curvefold", f"KL tri {nx}x{ny}x2", curvefold_cantilever(ref, lams, nx, ny)))
        report("a. cantilever under end shear (Sze 3.1)", table, ("U", "W"), runs, (0.25, 0.5, 0.75))
        print("exact elastica at P = 4: W = 6.6996, -U = 3.2894 (the table's S4R 16x1: 6.698, 3.286)")

    if args.case in ("c", "both"):
        print(
            "\nWARNING: with this set-up Kratos' Newton does not converge on the slit annular plate (at "
            "the first level, also with --substeps 10); the Kratos numbers below are not a solution."
        )
        ref, table = _table("c_slit_annular_plate.json")
        g = ref["geometry"]
        Ri, Ro = g["R_inner"], g["R_outer"]
        lams = sorted(k for k in table if k > 0)
        prm = {
            "E": ref["material"]["E"],
            "nu": ref["material"]["nu"],
            "t": ref["thickness"],
            "vector": [0.0, 0.0, ref["load"]["q_max"] * (Ro - Ri)],
            "tol": args.tol,
        }
        runs = []
        nr0, nt0 = (int(v) for v in args.annulus_mesh.split("x"))
        for element, nr, nt in (("ShellThinElementCorotational3D4N", nr0, nt0),):
            # node (k around, j radial) = k·(nr+1) + j; θ = 0 row clamped, θ = 2π row (separate nodes) loaded
            k, j = np.meshgrid(np.arange(nt + 1), np.arange(nr + 1), indexing="ij")
            r, th = Ri + (Ro - Ri) * j.ravel() / nr, 2 * np.pi * k.ravel() / nt
            nodes = np.column_stack([r * np.cos(th), r * np.sin(th), np.zeros(r.size)])
            loaded = np.arange(nt * (nr + 1), (nt + 1) * (nr + 1))

            def probes(get, loaded=loaded):
                return {"WA": get(loaded[0], "z"), "WB": get(loaded[-1], "z")}

            cells = grid_cells(nt, nr)[:, [0, 3, 2, 1]]  # counter-clockwise seen from +z
            res = kratos_path(
                km,
                sma,
                nodes,
                cells,
                element,
                np.arange(nr + 1),
                loaded,
                trapezoid(nr),
                prm,
                lams,
                args.substeps,
                probes,
                args.verbose,
            )
            runs.append(("Kratos", f"thin 4N {nr}x{nt}", res))
        if not args.no_curvefold:
            runs.append(("curvefold", f"KL tri {nr0}x{nt0}x2", curvefold_annulus(ref, lams, nr0, nt0)))
        report("c. slit annular plate (Sze 3.3)", table, ("WA", "WB"), runs, (0.1, 0.25, 0.5, 0.75))
    return 0


if __name__ == "__main__":
    sys.exit(main())
