"""The method registry: one table of the methods, the settings each accepts and their defaults.

Everything that offers a method to a user reads this table: the command line builds its
options from it, the Python API and the studies resolve their settings through it, and
the stamped `settings` of a results document are the resolved values. A setting a method
does not list is an error naming the setting, never silently ignored. A new method is one
module with a `solve_curve` and one `Method` row below.

    solve_curve(problem, heels_deg, method, settings, progress) -> CurveOutcome
      problem   : eqsolve.model.Problem (rigid / pressure overrides already applied)
      heels_deg : list of float, ascending
      method    : a name in METHODS
      settings  : {setting name: value}; missing ones take the registry's default
      progress  : callable(done: int, total: int, heel_deg: float) or None

    solve_free(problem, method, settings, heeling_moment_Nm, progress) -> CurveOutcome
      the floating attitude: one state with heel an unknown (record "heel_free": true)
      under a constant heeling moment (N m, toward +heel); methods whose row has no
      solve_free (relax) raise InputError

What each method can solve (a free heel, sensitivities, waves, membrane laws, contact
against each hull kind, or every bag rigid) is declared in its row and checked by
check_capabilities, with the same error wherever a problem meets a method.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any, Callable

from eqsolve.errors import InputError
from eqsolve.geometry.hulls import HULL_KINDS
from eqsolve.jit import compile_seconds
from eqsolve.methods import drainage
from eqsolve.methods.nlp import solver as nlp_solver
from eqsolve.methods.records import CurveOutcome, StateOutcome
from eqsolve.methods.relax import solver as relax_solver
from eqsolve.methods.skeleton import failed_record
from eqsolve.model.schema import MEMBRANES
from eqsolve.physics.acceptance import apply_acceptance, reference_length
from eqsolve.physics.rigid import NoEquilibrium
from eqsolve.results import state_from_document


def as_bool(value) -> bool:
    if isinstance(value, bool):
        return value
    raise ValueError(f"must be true or false, got {value!r}")


def as_damping(value):
    """'critical' or a finite number >= 0 (Pa s/m, the relax damping pressure per velocity)."""
    if isinstance(value, str) and value.strip().lower() == "critical":
        return "critical"
    v = _finite(value, "must be a number >= 0 or 'critical'")
    if v < 0:
        raise ValueError(f"must be a number >= 0 or 'critical', got {value!r}")
    return v


def _finite(value, message):
    if isinstance(value, bool):
        raise ValueError(f"{message}, got {value!r}")
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{message}, got {value!r}") from None
    if not math.isfinite(v):
        raise ValueError(f"{message}, got {value!r}")
    return v


def positive_or_none(value):
    """None (the method derives it from the problem) or a finite number > 0."""
    if value is None:
        return None
    v = _finite(value, "must be a number > 0")
    if v <= 0:
        raise ValueError(f"must be a number > 0, got {value!r}")
    return v


def positive_int_or_none(value):
    """None (the method's own default) or a whole number > 0; the command line gives text."""
    if value is None:
        return None
    v = value
    if isinstance(value, str):
        try:
            v = float(value)
        except ValueError:
            raise ValueError(f"must be a whole number > 0, got {value!r}") from None
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) \
            or v != int(v) or int(v) <= 0:
        raise ValueError(f"must be a whole number > 0, got {value!r}")
    return int(v)


@dataclass(frozen=True)
class Setting:
    """One option of a method.

    name     : the key in `settings` (and in the stamped results)
    default  : the value when not given; None where the method derives it from the problem
               (the help says how)
    parse    : value -> validated value; raises ValueError with a message for the user
    help     : one line for --help and docs/cli.md
    flag     : the command-line option, or None when only the API and studies set it.
               A bool setting is a switch: --X when its default is False, --X / --no-X
               when it is True. Any other setting takes one value, given to `parse` as
               the text typed.
    metavar  : the value's name in --help (default: the flag's name in capitals)
    """

    name: str
    default: Any
    parse: Callable[[Any], Any]
    help: str
    flag: str | None = None
    metavar: str | None = None

    @property
    def is_switch(self) -> bool:
        return isinstance(self.default, bool)


@dataclass(frozen=True)
class Method:
    name: str
    summary: str
    solve_curve: Callable
    settings: tuple[Setting, ...] = ()
    #: solve_free(problem, settings, heeling_moment_Nm, progress, system) -> CurveOutcome:
    #: the floating attitude (heel free), or None when the method has none.
    solve_free: Callable | None = None
    # What the method can solve: declared here, checked once, by check_capabilities,
    # where a problem and a method meet (registry.solve_curve / solve_free, eqsolve.api,
    # the studies), so that nothing is dropped silently.
    #: The hull kinds against which this method resolves the contact of flexible bags
    #: (through the kind's closed-form or sampled implicit). A flexible bag on another
    #: kind is an InputError, never a run without contact. None: the method makes every
    #: bag rigid (rigid_only), so no contact is needed.
    contact_hull_kinds: tuple[str, ...] | None = ()
    #: whether it solves beneath a regular wave (Problem.wave); one that does not
    #: refuses a problem with one rather than solve it in calm water.
    waves: bool = True
    #: the membrane laws (Bag.membrane) of the flexible bags it solves
    membranes: tuple[str, ...] = MEMBRANES
    #: every bag solved rigid at its design shape, whatever the file says
    rigid_only: bool = False

    @property
    def free_heel(self) -> bool:
        """Whether it solves the floating attitude (heel free): it has a solve_free."""
        return self.solve_free is not None

    @property
    def sensitivities(self) -> bool:
        """Whether it gives the pressure derivatives (it has the `sensitivity` setting)."""
        return self.setting("sensitivity") is not None

    def setting(self, name) -> Setting | None:
        return next((s for s in self.settings if s.name == name), None)

    def defaults(self) -> dict:
        return {s.name: s.default for s in self.settings}

    def resolve(self, given: dict | None, source: str = "settings") -> dict:
        """Every setting of this method, the given ones validated, the rest defaulted.

        An unknown or invalid setting raises InputError(source, name, why).
        """
        given = dict(given or {})
        out = self.defaults()
        for name, value in given.items():
            s = self.setting(name)
            if s is None:
                accepted = ", ".join(x.name for x in self.settings) or "none"
                raise InputError(source, name, f"not a setting of method {self.name} "
                                 f"(its settings: {accepted})")  # fmt: skip
            try:
                out[name] = s.parse(value)
            except ValueError as err:
                raise InputError(source, name, str(err)) from None
        return out


SENSITIVITY = Setting(
    "sensitivity", False, as_bool,
    "add the derivatives of M and GZ with respect to bag pressure to every state",
    "--sensitivity",
)  # fmt: skip

METHODS: dict[str, Method] = {
    m.name: m
    for m in (
        Method(
            "nlp",
            "minimum of total potential at each imposed heel (CasADi/IPOPT); flexible bags",
            nlp_solver.solve_curve,
            (SENSITIVITY,),
            solve_free=nlp_solver.solve_free,
            contact_hull_kinds=tuple(HULL_KINDS),
        ),
        Method(
            "relax",
            "the source paper's damped pressure method, time stepped to rest",
            relax_solver.solve_curve,
            (
                Setting("damping", "critical", as_damping,
                        "damping pressure per velocity, Pa s/m, or 'critical' (the heave "
                        "mode's critical damping)", "--damping", "C|critical"),
                Setting("mass_scaling", True, as_bool,
                        "scale the flexible nodes' masses up to a stable time step",
                        "--mass-scaling"),
                Setting("time_step_s", None, positive_or_none,
                        "target time step of the mass scaling, s (default: derived)"),
                Setting("max_heave_periods", 100.0, positive_or_none,
                        "cap on simulated time per state, in heave periods of the "
                        "dynamic system (docs/relax.md, Stopping)"),
                Setting("max_time_s", None, positive_or_none,
                        "cap on simulated time per state, s (default: max_heave_periods "
                        "x the heave period)"),
                Setting("max_steps", None, positive_int_or_none,
                        "cap on time steps per state (default: max_time_s / time step)"),
                Setting("stall_periods", 2.0, positive_or_none,
                        "stall window, in heave periods: at rest within the floor when "
                        "the window shows it (docs/relax.md, Stopping)"),
                Setting("continuation_step_deg", 10.0, positive_or_none,
                        "largest heel step between two relaxed states; heels further "
                        "apart are walked through unreported intermediate heels",
                        "--continuation-step", "DEG"),
                Setting("ke_tol_J", None, positive_or_none,
                        f"kinetic-energy tolerance, J (default: {relax_solver.KE_TOL:g} "
                        "x weight x hull length)"),
                Setting("force_tol_N", None, positive_or_none,
                        f"force-residual tolerance, N (default: "
                        f"{relax_solver.FORCE_TOL:g} x weight)"),
                Setting("moment_tol_Nm", None, positive_or_none,
                        f"moment-residual tolerance, N m (default: {relax_solver.FORCE_TOL:g} x "
                        "weight x hull length)"),
                Setting("contact_stiffness_N_per_m", None, positive_or_none,
                        "penalty contact stiffness, N/m (default: 0.1 E t of the stiffest "
                        "bag)"),
            ),
            contact_hull_kinds=tuple(HULL_KINDS),
            # Its per-element centroid pressure and explicit dynamics have no wave yet.
            waves=False,
            # Its membrane forces are SVK's.
            membranes=("svk",),
        ),
        Method(
            "drainage",
            "every bag rigid at its design shape: classical hydrostatics, free heave and trim",
            drainage.solve_curve,
            solve_free=drainage.solve_free,
            contact_hull_kinds=None,
            rigid_only=True,
        ),
    )
}


def method(name: str, source: str = "settings") -> Method:
    try:
        return METHODS[name]
    except KeyError:
        raise InputError(source, "method", f"unknown method {name!r} "
                         f"(one of {', '.join(METHODS)})") from None  # fmt: skip


#: The names a message gives the membrane laws (model.schema.MEMBRANES).
MEMBRANE_NAMES = {"svk": "SVK", "tension-field": "tension-field"}
#: The fields an entry point names in a capability error (check_capabilities).
CAPABILITY_FIELDS = {"method": "method", "heels": "heel", "sensitivity": "sensitivity"}


def _able(test) -> str:
    return ", ".join(n for n, x in METHODS.items() if test(x))


def check_capabilities(problem, m: Method, *, free_heel=False, sensitivity=False,
                       source: str = "settings", fields=None) -> None:
    """InputError unless method `m` can solve `problem` as asked, from its row's
    declarations: a free heel, sensitivities, a wave, the membranes of the flexible bags,
    their contact against the hull kind. `fields` renames the fields an entry point
    reports ({"method", "heels", "sensitivity"}: CAPABILITY_FIELDS)."""
    fld = {**CAPABILITY_FIELDS, **(fields or {})}
    if free_heel and not m.free_heel:
        raise InputError(source, fld["heels"], f"method {m.name} has no free heel "
                         f"(methods with one: {_able(lambda x: x.free_heel)})")  # fmt: skip
    if sensitivity and not m.sensitivities:
        able = [n for n, x in METHODS.items() if x.sensitivities]
        raise InputError(source, fld["sensitivity"], f"method {m.name} gives no sensitivities "
                         f"({', '.join(able)} {'does' if len(able) == 1 else 'do'})")
    if sensitivity and free_heel:
        raise InputError(source, fld["sensitivity"], "not available with a free heel")
    if getattr(problem, "wave", None) is not None and not m.waves:
        raise InputError(source, fld["method"], f"method {m.name} cannot solve in a wave "
                         f"(methods that can: {_able(lambda x: x.waves)})")
    if m.rigid_only:
        return
    _check_membranes(problem, m)
    _check_contact(problem, m, source, fld["method"])


def _check_membranes(problem, m: Method) -> None:
    """A flexible bag's membrane law is one the method solves; the error names the bag's
    field of the problem file."""
    for k, bag in enumerate(problem.bags):
        if not bag.rigid and bag.membrane not in m.membranes:
            laws = " and ".join(MEMBRANE_NAMES.get(x, x) for x in m.membranes)
            able = " or ".join(n for n, x in METHODS.items()
                               if not x.rigid_only and bag.membrane in x.membranes)
            raise InputError(str(problem.file or "problem"), f"bag[{k}].membrane",
                             f"{bag.membrane!r} is not available with --method {m.name} "
                             f"(its membrane is {laws}): use --method {able}, or membrane "
                             f"= \"{m.membranes[0]}\"")  # fmt: skip


def _check_contact(problem, m: Method, source, field) -> None:
    """The method resolves the contact of the flexible bags against the hull kind."""
    if m.contact_hull_kinds is None or all(b.rigid for b in problem.bags):
        return
    kind = problem.body.hull.kind
    if kind not in m.contact_hull_kinds:
        able = _able(lambda x: x.contact_hull_kinds is None or kind in x.contact_hull_kinds)
        raise InputError(source, field, f"method {m.name} cannot resolve the contact of "
                         f"flexible bags against a {kind} hull (methods that can: "
                         f"{able}; or make the bags rigid)")


def check_supported(problem, m: Method, source: str = "settings") -> None:
    """The contact part of check_capabilities (Method.contact_hull_kinds)."""
    _check_contact(problem, m, source, "method")


def accepted(problem, outcome: CurveOutcome) -> CurveOutcome:
    """Every state's `converged` decided by physics.acceptance, in this one place for
    every method: a state the solver called converged whose numbers are not finite or
    whose independent residuals exceed the documented tolerance is reported not
    converged, with the reason, and its numbers null."""
    for state in outcome.states:
        hull = (state.meshes or {}).get("hull")
        length = reference_length(hull.vertices) if hull is not None else 1.0
        state.record = state_from_document(apply_acceptance(state.record, problem.weight,
                                                            length))
    return outcome


def timed(outcome: CurveOutcome, t0: float, compile0: float) -> CurveOutcome:
    """The run's timing_s (docs/reference.md): build (the method's set-up before the
    states: the system, the NLP and its kernels, as the method stamps it in build_s),
    compile (of which: compiling kernels to C, 0 with a warm cache), states (the rest:
    the upright start, every state and its check) and total, measured from t0; and each
    state's own timing_s where its method gave none (all of its wall time the solve)."""
    total = time.perf_counter() - t0
    build = float((outcome.settings or {}).get("build_s") or 0.0)
    for state in outcome.states:
        if "timing_s" not in state.record:
            state.record = state_from_document({**state.record, "timing_s": {
                "solve": float(state.record.get("wall_s") or 0.0), "refine": 0.0,
                "check": 0.0}})
    outcome.timing_s = {"build": build, "compile": compile_seconds() - compile0,
                        "states": max(total - build, 0.0), "total": total}
    return outcome


def no_equilibrium(problem, heels_deg, err, heel_free=False) -> CurveOutcome:
    """Every state not converged: the rigid start the continuation needs does not exist."""
    reason = f"no equilibrium: {err}"
    return CurveOutcome([StateOutcome(failed_record(h, 0.0, reason, problem,
                                                    heel_free=heel_free))
                         for h in heels_deg])  # fmt: skip


def solve_curve(problem, heels_deg, method_name, settings=None, progress=None) -> CurveOutcome:
    m = method(method_name)
    resolved = m.resolve(settings)
    check_capabilities(problem, m, sensitivity=bool(resolved.get("sensitivity")))
    t0, c0 = time.perf_counter(), compile_seconds()
    try:
        outcome = m.solve_curve(problem, list(heels_deg), resolved, progress)
    except NoEquilibrium as err:
        outcome = no_equilibrium(problem, list(heels_deg), err)
    return timed(accepted(problem, outcome), t0, c0)


def _free_progress(progress):
    """progress as a method calls it, with the heel of a free state that found no
    attitude (a capsize: heel None in its record) given as NaN: a callback is always
    handed a number."""
    if progress is None:
        return None

    def call(done, total, heel_deg):
        progress(done, total, float("nan") if heel_deg is None else heel_deg)

    return call


def solve_free(problem, method_name, settings=None, heeling_moment_Nm=0.0,
               progress=None) -> CurveOutcome:
    """The floating attitude (one state, heel free) under a constant heeling moment (N m,
    heeling toward +heel); a method without one is an InputError."""
    m = method(method_name)
    resolved = m.resolve(settings)
    check_capabilities(problem, m, free_heel=True,
                       sensitivity=bool(resolved.get("sensitivity")))
    t0, c0 = time.perf_counter(), compile_seconds()
    try:
        outcome = m.solve_free(problem, resolved, heeling_moment_Nm, _free_progress(progress))
    except NoEquilibrium as err:
        outcome = no_equilibrium(problem, [None], err, heel_free=True)
    return timed(accepted(problem, outcome), t0, c0)
