"""The bundled curve with the tension-field membrane, beside SVK and rigid bags.

    python benchmarks/tension_field.py [--figure-only | --width-study]

Solves the bundled model (problems/ac313_1to5.toml) at 0:5:90 deg three ways, one after
the other in this one script (so that the time ratios compare runs on the same machine
state):

  svk     nlp, the file as it is (every flexible bag St Venant-Kirchhoff, the default);
  tf      nlp, membrane = "tension-field" on every flexible bag (default smoothing
          width: 1 % of each bag's design hoop strain, docs/tension-field.md);
  rigid   drainage: the bags rigid at their design shape.

Writes benchmarks/tension_field.json: per heel M (N m), GZ (m), IPOPT iterations and
wall time of each curve; the differences tf - svk, svk - rigid and tf - rigid; the
cost of tf against svk (total and per-state wall time, iterations); the wrinkled and
slack share of each bag's skin in the tf and svk states. Then draws
docs/figures/tension_field_bundled.png from the JSON (--figure-only: only that).
--width-study adds "barge_width_study" to the JSON: the test barge's M at 0, 10, 20 deg
for smoothing widths 10, 1, 0.1 and 0.01 times the default, beside SVK (about 30 s).
docs/validation.md (section "Membrane law of the bundled model") reads the numbers.
"""

from __future__ import annotations

import dataclasses
import json
import sys
import time
from pathlib import Path

import numpy as np

from eqsolve.energy import tension_field as tf
from eqsolve.methods import drainage
from eqsolve.methods.nlp import api as nlp
from eqsolve.model.loader import load_problem
from eqsolve.physics.system import build_system

ROOT = Path(__file__).resolve().parents[1]
BUNDLED = ROOT / "problems" / "ac313_1to5.toml"
OUT = Path(__file__).with_suffix(".json")
FIGURE = ROOT / "docs" / "figures" / "tension_field_bundled.png"
HEELS = [float(h) for h in np.arange(0.0, 90.1, 5.0)]


def with_membrane(prob, membrane):
    bags = tuple(b if b.rigid else dataclasses.replace(b, membrane=membrane) for b in prob.bags)
    return dataclasses.replace(prob, bags=bags)


def skin_states(system, curve):
    """Per state {bag: {taut, wrinkled, slack, compressed}}: the shares of its faces in
    each state by the exact criteria (energy.tension_field.wrinkle_state) on the solved
    shape against the design shape (strains are the shape's alone, whatever the frame),
    and the share whose SVK second principal stress is below -10 % of the design hoop
    stress, i.e. e2 + nu e1 < -0.1 (1 - nu^2) p R / (E t)."""
    out = []
    for state in curve.states:
        row = {}
        for bag, bs in zip(system.problem.bags, system.bags):
            if bag.rigid or bag.name not in state.meshes:
                continue
            X, faces, X0 = state.meshes[bag.name].vertices, bs.mesh.faces, bs.mesh.vertices
            nu = bag.poisson_ratio
            s = np.bincount(tf.wrinkle_state(X, faces, X0, nu), minlength=3) / len(faces)
            e1, e2 = tf.principal_strains(X, faces, X0)
            hoop = bag.pressure * bag.radius / (bag.youngs_modulus * bag.thickness)
            comp = float(np.mean(e2 + nu * e1 < -0.1 * (1 - nu * nu) * hoop))
            row[bag.name] = {"taut": round(float(s[0]), 4), "wrinkled": round(float(s[1]), 4),
                             "slack": round(float(s[2]), 4), "compressed": round(comp, 4)}
        out.append(row)
    return out


def run(name, solve):
    t0 = time.perf_counter()

    def progress(k, n, heel):
        print(f"  {name} {k}/{n}: {heel:g} deg at {time.perf_counter() - t0:.0f} s", flush=True)

    curve = solve(progress)
    total = time.perf_counter() - t0
    rows = []
    for s in curve.states:
        r = s.record
        rows.append({"heel_deg": r["heel_deg"], "converged": bool(r["converged"]),
                     "M_Nm": r.get("righting_moment_Nm"), "GZ_m": r.get("gz_m"),
                     "iterations": r.get("iterations"), "wall_s": r.get("wall_s"),
                     "stable": r.get("stable")})
    build = (curve.settings or {}).get("build_s")
    print(f"{name}: total {total:.1f} s (build {build}), "
          f"{sum(r['converged'] for r in rows)}/{len(rows)} converged", flush=True)
    return curve, {"total_s": total, "build_s": build, "states": rows}


BARGE = ROOT / "tests" / "data" / "barge_two_spheres.toml"
WIDTH_FACTORS = (10.0, 1.0, 0.1, 0.01)


def width_study():
    """The smoothing width's cost on a whole model: the test barge at 0, 10, 20 deg (taut
    at 10, wrinkled against the hull at 20) with eps = 10, 1, 0.1, 0.01 times the
    default (1 % of the design hoop strain), beside SVK: M and IPOPT iterations."""
    prob = load_problem(BARGE)
    heels = [0.0, 10.0, 20.0]
    c = nlp.solve_curve(prob, heels, {"sensitivity": False})
    out = {"heels_deg": heels,
           "svk": {"M_Nm": [s.record["righting_moment_Nm"] for s in c.states],
                   "iterations": [s.record["iterations"] for s in c.states]},
           "tf": []}
    for f in WIDTH_FACTORS:
        bags = []
        for b in prob.bags:
            b = dataclasses.replace(b, membrane="tension-field")
            bags.append(dataclasses.replace(b, tension_field_width=f * b.membrane_width))
        p = dataclasses.replace(prob, bags=tuple(bags))
        c = nlp.solve_curve(p, heels, {"sensitivity": False})
        row = {"width_factor": f, "width": p.bags[0].membrane_width,
               "converged": all(s.record["converged"] for s in c.states),
               "M_Nm": [s.record["righting_moment_Nm"] for s in c.states],
               "iterations": [s.record["iterations"] for s in c.states]}
        out["tf"].append(row)
        print(f"  barge, width {row['width']:.1e}: M {row['M_Nm']} it {row['iterations']}",
              flush=True)
    return out


def main(argv=None):
    args = set(argv if argv is not None else sys.argv[1:])
    if "--width-study" in args:  # added to the JSON of the curves
        data = json.loads(OUT.read_text())
        data["barge_width_study"] = width_study()
        OUT.write_text(json.dumps(data, indent=1) + "\n")
        return
    if "--figure-only" not in args:
        prob = load_problem(BUNDLED)
        out = {"problem": BUNDLED.name, "heels_deg": HEELS}
        svk_system = build_system(prob)
        svk_curve, out["svk"] = run("svk", lambda pr: nlp.solve_curve(prob, HEELS, {}, pr,
                                                                        system=svk_system))
        tf_prob = with_membrane(prob, "tension-field")
        out["tf_width"] = {b.name: b.membrane_width for b in tf_prob.bags if not b.rigid}
        tf_system = build_system(tf_prob)
        tf_curve, out["tf"] = run("tf", lambda pr: nlp.solve_curve(tf_prob, HEELS, {}, pr,
                                                                     system=tf_system))
        # taut / wrinkled / slack share of each bag's faces (also of the SVK states:
        # where SVK's skin is in compression)
        out["tf_skin_taut_wrinkled_slack"] = skin_states(tf_system, tf_curve)
        out["svk_skin_taut_wrinkled_slack"] = skin_states(svk_system, svk_curve)
        _, out["rigid"] = run("rigid", lambda pr: drainage.solve_curve(prob, HEELS, {}, pr))
        M = {k: np.array([r["M_Nm"] for r in out[k]["states"]], float)
             for k in ("svk", "tf", "rigid")}
        G = {k: np.array([r["GZ_m"] for r in out[k]["states"]], float)
             for k in ("svk", "tf", "rigid")}
        out["differences"] = {
            f"{a}_minus_{b}": {"M_Nm": (M[a] - M[b]).tolist(), "GZ_m": (G[a] - G[b]).tolist()}
            for a, b in (("tf", "svk"), ("svk", "rigid"), ("tf", "rigid"))}
        # the share of the flexible-against-rigid difference that SVK's compressive
        # stiffness accounts for, where that difference is not small
        d_sr, d_tr = M["svk"] - M["rigid"], M["tf"] - M["rigid"]
        big = np.abs(d_sr) > 0.05 * np.abs(M["rigid"]).max()
        out["differences"]["tf_minus_svk_over_svk_minus_rigid"] = [
            float((t - s) / s) if b else None for t, s, b in zip(d_tr, d_sr, big)]
        cost = {}
        for key in ("total_s", "build_s"):
            cost[key] = out["tf"][key] / out["svk"][key]
        w = {k: np.array([r["wall_s"] for r in out[k]["states"]], float) for k in ("svk", "tf")}
        it = {k: np.array([r["iterations"] for r in out[k]["states"]], float)
              for k in ("svk", "tf")}
        cost["wall_per_state_after_first"] = float(w["tf"][1:].mean() / w["svk"][1:].mean())
        cost["iterations_total"] = float(it["tf"].sum() / it["svk"].sum())
        cost["seconds_per_iteration"] = float((w["tf"].sum() / it["tf"].sum())
                                              / (w["svk"].sum() / it["svk"].sum()))
        out["cost_tf_over_svk"] = cost
        OUT.write_text(json.dumps(out, indent=1) + "\n")
        print(f"tf/svk: total {cost['total_s']:.2f}, per state after the first "
              f"{cost['wall_per_state_after_first']:.2f}, iterations "
              f"{cost['iterations_total']:.2f}, per iteration {cost['seconds_per_iteration']:.2f}")
        for k, h in enumerate(HEELS):
            print(f"  {h:5.1f} deg  M svk {M['svk'][k]:9.2f}  tf {M['tf'][k]:9.2f}  rigid "
                  f"{M['rigid'][k]:9.2f} N m   tf-svk {M['tf'][k] - M['svk'][k]:+8.2f}  it "
                  f"{int(it['svk'][k]):3d}/{int(it['tf'][k]):3d}  s {w['svk'][k]:5.2f}/"
                  f"{w['tf'][k]:5.2f}")
    figure(json.loads(OUT.read_text()))


def figure(data):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    h = np.array(data["heels_deg"])
    G = {k: np.array([np.nan if r["GZ_m"] is None else r["GZ_m"] for r in data[k]["states"]])
         for k in ("svk", "tf", "rigid")}
    fig, (ax, bx) = plt.subplots(2, 1, figsize=(8.0, 7.2), sharex=True,
                                 gridspec_kw={"height_ratios": [3, 2]})
    styles = {"rigid": ("rigid bags (drainage)", "0.45", "--", "s"),
              "svk": ("flexible, SVK membrane (default)", "C0", "-", "o"),
              "tf": ("flexible, tension-field membrane", "C3", "-", "^")}
    for k in ("rigid", "svk", "tf"):
        label, c, ls, mk = styles[k]
        ax.plot(h, G[k] * 1e3, ls, color=c, marker=mk, ms=4, label=label)
    ax.axhline(0.0, color="k", lw=0.6)
    ax.set_ylabel("righting arm GZ (mm)")
    ax.set_title(f"Bundled model ({data['problem']}): righting arm by membrane law\n"
                 "nlp at heel 0:5:90 deg, default meshes and bag pressures", fontsize=11)
    ax.legend(loc="best", fontsize=9)
    ax.grid(alpha=0.3)
    diffs = (("tf", "svk", "tension-field - SVK", "C3", "-"),
             ("svk", "rigid", "SVK - rigid", "C0", "--"),
             ("tf", "rigid", "tension-field - rigid", "C1", ":"))
    for a, b, label, c, ls in diffs:
        bx.plot(h, (G[a] - G[b]) * 1e3, ls, color=c, marker=".", label=label)
    bx.axhline(0.0, color="k", lw=0.6)
    bx.set_xlabel("heel (deg)")
    bx.set_ylabel("difference in GZ (mm)")
    bx.legend(loc="best", fontsize=9)
    bx.grid(alpha=0.3)
    bx.set_xticks(np.arange(0, 91, 10))
    c = data["cost_tf_over_svk"]
    bx.set_title(f"differences (cost of tension-field against SVK: wall time "
                 f"{c['total_s']:.2f}x, IPOPT iterations {c['iterations_total']:.2f}x)",
                 fontsize=9)
    fig.tight_layout()
    FIGURE.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(FIGURE, dpi=130)
    print(f"wrote {FIGURE.relative_to(ROOT)}")


if __name__ == "__main__":
    main()
