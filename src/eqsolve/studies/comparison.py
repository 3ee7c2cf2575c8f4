"""The rigid-bag comparison of a run (`--compare rigid`): the same load case with every
bag rigid at its design shape, solved by drainage at the same heels.

    rigid_comparison(problem, heels_deg, settings=None, progress=None) -> dict

returns the results document's "comparison" entry, {"states", "summary"}, built by the
same build_document as the run itself, so that its summary is computed by the same
definitions and the figure overlays like with like. Drainage takes seconds where the
flexible solve takes minutes, which is why it is the reference curve.
"""

from __future__ import annotations

from eqsolve.methods.registry import solve_curve
from eqsolve.report.document import build_document

COMPARISON_METHOD = "drainage"


def rigid_document(problem, heels_deg, settings=None, progress=None) -> dict:
    """The whole results document of the rigid-bag drainage curve of `problem`.

    problem   : eqsolve.model.Problem as the run solved it (pressures and failed bags
                applied); its bags are made rigid here
    heels_deg : the run's heels, deg
    settings  : the run's settings to record (pressure_override_Pa, failed_bags, ...);
                rigid is set true
    progress  : passed to the solver (an eqsolve.cli.progress.Progress or None)
    """
    rigid = problem.with_rigid_bags()
    curve = solve_curve(rigid, list(heels_deg), COMPARISON_METHOD, {}, progress)
    merged = {**dict(settings or {}), "rigid": True}
    merged.pop("bag_model", None)  # the comparison's own, from its problem and method
    return build_document(rigid, COMPARISON_METHOD, curve, merged)


def rigid_free_document(problem, heeling_moment_Nm, settings=None) -> dict:
    """The results document of the rigid-bag drainage floating attitude of `problem`
    under the same heeling moment (the comparison of a `--heel free` run: its one state
    may have no heel, a capsize, and the rigid bags may still float)."""
    from eqsolve.methods.registry import solve_free

    rigid = problem.with_rigid_bags()
    moment = float(heeling_moment_Nm or 0.0)
    curve = solve_free(rigid, COMPARISON_METHOD, {}, moment)
    merged = {**dict(settings or {}), "rigid": True, "heeling_moment_Nm": moment}
    merged.pop("bag_model", None)
    return build_document(rigid, COMPARISON_METHOD, curve, merged)


def comparison_entry(document) -> dict:
    """The "comparison" key of a results document made from the rigid-bag document:
    {"states", "summary"}, each as in a results document (the method is always
    COMPARISON_METHOD and every bag rigid, so neither is repeated)."""
    return {"states": document["states"], "summary": document["summary"]}


def rigid_comparison(problem, heels_deg, settings=None, progress=None) -> dict:
    """The "comparison" entry of the results document (module doc)."""
    return comparison_entry(rigid_document(problem, heels_deg, settings, progress))


def rigid_free_comparison(problem, heeling_moment_Nm, settings=None) -> dict:
    """The "comparison" entry of a free-heel run (rigid_free_document)."""
    return comparison_entry(rigid_free_document(problem, heeling_moment_Nm, settings))
