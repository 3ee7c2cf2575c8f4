"""The force residual's history of one flexible relax state: why it stalls above a floor.

    python benchmarks/relax_residual_history.py run [--heel 30] [--no-mass-scaling]
        [--max-steps N] [--hull-mesh H --bag-mesh B] [--out FILE.json]
    python benchmarks/relax_residual_history.py plot JSON|DIR [JSON|DIR...]
        [--figure docs/figures/relax_residual_history.png]

`run` relaxes one state of the bundled model (default meshes, critical damping)
through the library with the given settings and the stall detector switched off
(`stall_periods` large), so the run goes to its cap, and writes the history (force
residual on the nodes in contact and on the rest, kinetic energy, M) and the
modal numbers that explain the floor: the heave mode's frequency and its critical
damping, the damping ratio that damping leaves the fastest membrane mode and a
contact node's penalty mode, and the step. `plot` draws docs/figures/relax_residual_history.png.
docs/relax.md, "Stopping", has the figures.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

from eqsolve.methods.relax import api as relax  # noqa: E402
from eqsolve.methods.relax.solver import Relax  # noqa: E402
from eqsolve.methods.registry import method  # noqa: E402
from eqsolve.model.loader import load_problem  # noqa: E402

BUNDLED = ROOT / "problems" / "ac313_1to5.toml"


def modal_numbers(problem, settings) -> dict:
    """Frequencies and damping ratios of the modes that set the residual's floor."""
    r = Relax(problem, method("relax").resolve(settings))
    m, plan, s = r.model, r.plan, r.plan.settings
    k_heave = m.rho_g * plan.waterplane_area
    w_heave = float(np.sqrt(k_heave / m.system.total_mass))
    c = plan.damping
    # c A_i v_i on a node of mass m_i: a mass-proportional damping alpha_i = c A_i / m_i,
    # so a mode at omega has zeta = alpha / (2 omega) (bag nodes: alpha nearly uniform).
    alpha = c * m.node_area / plan.node_mass
    w_max = 2 * 0.8 / s["time_step_s"]  # the step is 0.8 x 2 / omega_max
    w_contact = np.sqrt(m.k_contact / plan.node_mass)
    return {
        "heave_omega_rad_s": w_heave,
        "heave_period_s": 2 * np.pi / w_heave,
        "damping_Pa_s_per_m": c,
        "node_alpha_median_per_s": float(np.median(alpha)),
        "fastest_mode_omega_rad_s": w_max,
        "fastest_mode_zeta": float(np.median(alpha) / (2 * w_max)),
        "contact_omega_median_rad_s": float(np.median(w_contact)),
        "contact_mode_zeta": float(np.median(alpha / (2 * w_contact))),
        "time_step_s": s["time_step_s"],
        "steps_per_heave_period": float(2 * np.pi / w_heave / s["time_step_s"]),
        "membrane_mode_zeta_at_10_heave": float(np.median(alpha) / (2 * 10 * w_heave)),
    }


def remeshed(problem, hull, bags):
    import dataclasses

    body = problem.body
    if hull is not None:
        body = dataclasses.replace(body, hull=dataclasses.replace(body.hull, mesh_size=hull))
    bag_list = problem.bags
    if bags is not None:
        bag_list = tuple(dataclasses.replace(b, mesh_size=bags) for b in problem.bags)
    return dataclasses.replace(problem, body=body, bags=bag_list)


def run(args):
    prob = remeshed(load_problem(BUNDLED), args.hull_mesh, args.bag_mesh)
    settings = {"mass_scaling": not args.no_mass_scaling, "max_steps": args.max_steps,
                "max_time_s": 1e4, "stall_periods": 1e6, "continuation_step_deg": 90.0}
    settings = {k: v for k, v in settings.items() if method("relax").setting(k) is not None}
    t0 = time.perf_counter()
    out = relax.solve_curve(prob, [args.heel], settings)
    wall = time.perf_counter() - t0
    st = out.states[0]
    argv = sys.argv[2:]
    if "--out" in argv:  # where it was written is no part of the measurement
        k = argv.index("--out")
        argv = argv[:k] + argv[k + 2:]
    argv = [a for a in argv if not a.startswith("--out=")]
    doc = {"command": "python benchmarks/relax_residual_history.py run " + " ".join(argv),
           "heel_deg": args.heel, "wall_s": wall,
           "mesh_m": {"hull": prob.body.hull.mesh_size, "bags": prob.bags[0].mesh_size}, "settings": out.settings,
           "record": {k: st.record.get(k) for k in ("converged", "righting_moment_Nm",
                                                    "iterations", "stop", "failure")},
           "modes": modal_numbers(prob, settings), "history": st.history}
    Path(args.out).write_text(json.dumps(doc, default=float, indent=1))
    print(json.dumps({k: doc[k] for k in ("wall_s", "record", "modes")}, default=float,
                     indent=1))


def load(path: Path, heel: float) -> dict:
    """A `run` JSON, or an eqsolve --out directory (curve.json and its history CSV)."""
    if path.is_file():
        return json.loads(path.read_text())
    import csv

    curve = json.loads((path / "curve.json").read_text())
    with open(path / f"history_heel_{heel:+06.1f}.csv") as fh:
        rows = [{k: (float(v) if v not in ("", None) else None) for k, v in r.items()}
                for r in csv.DictReader(fh)]
    return {"heel_deg": heel, "settings": curve["settings"], "history": rows,
            "note": f"{curve['settings'].get('heel_spec')} curve, from the previous heel"}


def plot(args):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(3, 1, figsize=(8, 9), sharex=False)
    for path in args.json:
        doc = load(Path(path), args.heel)
        H = doc["history"]
        s = doc["settings"]
        t = np.array([r["time_s"] for r in H])
        label = ("mass scaling" if s["mass_scaling"] else "physical masses") + \
            f", dt = {s['time_step_s']:.2g} s"
        if doc.get("mesh_m"):
            label += f", mesh {doc['mesh_m']['hull']:g} / {doc['mesh_m']['bags']:g} m"
        if doc.get("note"):
            label += ", " + doc["note"]
        fr = np.array([r["force_residual_N"] for r in H])
        fc = np.array([r.get("force_residual_contact_N", np.nan) or np.nan for r in H])
        ff = np.array([r.get("force_residual_free_N", np.nan) or np.nan for r in H])
        ke = np.array([r["kinetic_energy_J"] for r in H])
        M = np.array([r["moment_Nm"] for r in H])
        (ln,) = axes[0].semilogy(t, fr, lw=0.8, label=label + ": max |f_i|")
        axes[0].semilogy(t, fc, lw=0.6, ls=":", color=ln.get_color(),
                         label="  on nodes in contact")
        axes[0].semilogy(t, ff, lw=0.6, ls="--", color=ln.get_color(), label="  on the rest")
        axes[1].semilogy(t, np.maximum(ke, 1e-16), lw=0.8, color=ln.get_color(), label=label)
        axes[2].plot(t, M - M[-1], lw=0.8, color=ln.get_color(),
                     label=label + f": M(end) = {M[-1]:.2f} N m")
        tol_f, tol_ke = s["force_tol_N"], s["ke_tol_J"]
    axes[0].axhline(tol_f, color="k", lw=0.8, label=f"force_tol_N = {tol_f:.3g} N")
    axes[1].axhline(tol_ke, color="k", lw=0.8, label=f"ke_tol_J = {tol_ke:.2g} J")
    axes[0].set_ylabel("force residual (N)")
    axes[1].set_ylabel("kinetic energy (J)")
    axes[2].set_ylabel("M - M(end) (N m)")
    axes[2].set_xlabel("simulated time (s)")
    top = max(np.nanmax(fr), 1.0)
    axes[0].set_ylim(1e-3, 10 * top)
    axes[2].set_ylim(-6, 6)
    for ax in axes:
        ax.grid(True, which="both", lw=0.3)
        ax.legend(fontsize=7, loc="upper right")
    axes[0].set_title(f"relax, bundled model, heel {doc['heel_deg']:g} deg, critical damping")
    fig.tight_layout()
    fig.savefig(args.figure, dpi=110)
    print(args.figure)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run")
    r.add_argument("--heel", type=float, default=30.0)
    r.add_argument("--no-mass-scaling", action="store_true")
    r.add_argument("--max-steps", type=int, default=400_000)
    r.add_argument("--hull-mesh", type=float, help="hull mesh size, m (default: the file's)")
    r.add_argument("--bag-mesh", type=float, help="bag mesh size, m (default: the file's)")
    r.add_argument("--out", default=str(ROOT / "benchmarks" / "relax_residual_history.json"))
    p = sub.add_parser("plot")
    p.add_argument("json", nargs="+", help="run JSON files or eqsolve --out directories")
    p.add_argument("--heel", type=float, default=30.0, help="the state of a directory")
    p.add_argument("--figure", default=str(ROOT / "docs" / "figures" /
                                           "relax_residual_history.png"))
    args = ap.parse_args(argv)
    run(args) if args.cmd == "run" else plot(args)


if __name__ == "__main__":
    main()
