"""The report's first section: the run (title, problem and its sha256, method, solver
settings, command line, version), the load condition, the bags and the openings.

    run_section(result, command_line, title, author, revision) -> [flowables]
    run_date(result) -> str or None      the date of the run the document records
"""

from __future__ import annotations

from reportlab.platypus import Spacer

from eqsolve.report.pdf.layout import (
    FAIL, FRAME_W, H2, NOTE, SUBTITLE, TITLE, Cell, fmt, pairs, para, table,
)  # fmt: skip

#: settings shown on their own lines of the run table, not among the solver settings
OWN_LINES = ("bag_model", "heel_spec", "failed_bags", "pressure_override_Pa",
             "heeling_moment_Nm", "item_masses_kg")  # fmt: skip


def _setting_text(value) -> str:
    if isinstance(value, float):
        return f"{value:g}"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_setting_text(v) for v in value) + "]"
    if isinstance(value, dict) or hasattr(value, "items"):
        return "{" + ", ".join(f"{k}: {_setting_text(v)}" for k, v in value.items()) + "}"
    return "null" if value is None else str(value)


# --------------------------------------------------------------------------- run


def run_section(result, command_line, title, author, revision) -> list:
    prob = result.problem or {}
    settings = result.settings or {}
    name = str(prob.get("name"))
    out = [para(title or f"Lateral static stability: {name}", TITLE),
           para("eqsolve report: the righting moment and GZ against heel of a body "
                "floating on its flotation bags", SUBTITLE)]  # fmt: skip
    doc_lines = [(k, v) for k, v in (("author", author), ("revision", revision)) if v]
    if doc_lines:
        out += [pairs(doc_lines), Spacer(1, 6)]

    out.append(para("Run", H2))
    rows = [("problem", name), ("problem file", str(prob.get("file"))),
            ("problem sha256", Cell(prob.get("sha256"), mono=True)),
            ("method", f"{result.method} ({settings.get('bag_model')} bags)"),
            ("heels", str(settings.get("heel_spec") or f"{len(result.states)} states"))]
    other = {k: v for k, v in settings.items() if k not in OWN_LINES}
    if other:
        rows.append(("solver settings", Cell(", ".join(f"{k} = {_setting_text(v)}"
                                                      for k, v in other.items()), mono=True)))
    if command_line:
        line = command_line if isinstance(command_line, str) else " ".join(map(str, command_line))
        rows.append(("command line", Cell(line, mono=True)))
    rows.append(("eqsolve version", str(result.eqsolve_version)))
    date = run_date(result)
    if date:
        rows.append(("date of the run", date))
    out.append(pairs(rows))

    out += [para("Load condition", H2), pairs(_load_rows(result))]
    out += _bags(result)
    problem = result.solved
    if problem is not None and problem.openings:
        out.append(para("Openings (body frame)", H2))
        out.append(table(["opening", "x (m)", "y (m)", "z (m)"],
                         [[o.name, f"{o.position[0]:.4f}", f"{o.position[1]:.4f}",
                           f"{o.position[2]:.4f}"] for o in problem.openings],
                         [FRAME_W - 3 * 70.0, 70.0, 70.0, 70.0], right=(1, 2, 3)))  # fmt: skip
    return out


def run_date(result):
    """The date of the run when the document records one (a top-level `date`), else
    None: the report never stamps a date of its own."""
    date = result.get("date")
    return str(date) if date else None


def _load_rows(result) -> list:
    problem = result.solved
    settings = result.settings or {}
    env = result.environment or {}
    rows = [("total mass", f"{fmt(result.total_mass_kg, '.3f', 'kg')} "
                           f"(weight {fmt(result.weight_N, '.2f', 'N')})")]  # fmt: skip
    if problem is not None:
        b = problem.body
        extra = " (the failed bags' masses included)" if problem.failed else ""
        rows.append(("rigid body mass", f"{b.mass:.3f} kg{extra}"))
        cg = b.center_of_gravity
        rows.append(("rigid body CG (body frame)",
                     f"x {cg[0]:.4f}, y {cg[1]:.4f}, z {cg[2]:.4f} m"))
    else:
        rows.append(("rigid body mass, CG", "n/a: the document does not carry the problem "
                                            "it was solved for"))  # fmt: skip
    items = result.items or ()
    if items:
        changed = sorted(settings.get("item_masses_kg") or {})
        rows.append(("weight items", f"{len(items)}, summed into the rigid body"
                     + (f" (set for this run: {', '.join(changed)})" if changed else "")))
        for it in items:
            x, y, z = it["center_of_gravity_m"]
            rows.append((f"  {it['name']}", f"{fmt(it['mass_kg'], '.3f', 'kg')} at "
                                            f"x {x:.4f}, y {y:.4f}, z {z:.4f} m"))  # fmt: skip
    override = settings.get("pressure_override_Pa")
    rows.append(("pressure override", "none" if override is None else
                 (f"{override:.1f} Pa, every bag" if isinstance(override, (int, float))
                  else ", ".join(f"{k} {v:.1f} Pa" for k, v in override.items()))))
    failed = settings.get("failed_bags") or []
    rows.append(("failed bags", ", ".join(failed) if failed else "none"))
    mh = settings.get("heeling_moment_Nm")
    if mh is not None:
        rows.append(("heeling moment", f"{mh:.4g} N m"))
    wave = env.get("wave")
    if wave:
        rows.append(("wave", ", ".join(f"{k} {_setting_text(v)}" for k, v in wave.items())))
    rows.append(("environment", f"water density {fmt(env.get('water_density'), '.1f', 'kg/m³')}, "
                                f"g {fmt(env.get('gravity'), '.5f', 'm/s²')}, p_atm "
                                f"{fmt(env.get('atmospheric_pressure'), '.0f', 'Pa')}"))
    return rows


def _bags(result) -> list:
    problem = result.solved
    settings = result.settings or {}
    states = result.states
    # the design values are on every state's bag records but a failed state's, which
    # lists the bags' names only (a free heel that capsized has no other state)
    carrying = [s for s in states if s.bags and s.bags[0].design_volume_m3 is not None]
    bags = (carrying or states)[0].bags if states else ()
    if not bags:
        return []
    masses, kinds = {}, {}
    if problem is not None:
        masses = {x.name: x.mass for x in problem.bags}
        masses.update({f.name: f.bag.mass for f in problem.failed})
        kinds = {x.name: ("rigid" if x.rigid else "flexible") for x in problem.bags}
    if settings.get("bag_model") in ("rigid", "flexible"):
        kinds = {b.name: settings["bag_model"] for b in bags}
    rows = []
    for b in bags:
        volume = None if b.design_volume_m3 is None else 1000.0 * b.design_volume_m3
        pressure = None if b.design_pressure_Pa is None else b.design_pressure_Pa / 1000.0
        model = Cell("FAILED (no gas)", FAIL, bold=True) if b.failed else \
            kinds.get(b.name, "intact")
        rows.append([b.name, fmt(volume, ".2f"), fmt(pressure, ".2f"),
                     fmt(masses.get(b.name), ".3f"), model])
    out = [para("Bags", H2),
           table(["bag", "design volume (L)", "design pressure (kPa gauge)", "mass (kg)",
                  "model"], rows, [FRAME_W - 350.0, 85.0, 105.0, 65.0, 95.0],
                 right=(1, 2, 3))]  # fmt: skip
    notes = []
    if not carrying:
        notes.append("n/a: the design values are recorded with the states, and no state was "
                     "reached.")
    if result.method == "drainage":
        notes.append("drainage treats every bag as rigid at its design shape.")
    if notes:
        out.append(para(" ".join(notes), NOTE))
    return out
