"""Dynamic relaxation driver: actuation ramp, stable time step, damping, convergence and blow-up guard.

The driver is backend-free: it calls a backend's ``step``/``mix``/``zero_velocity`` (``kernels/``) and
decides everything else from the five scalars each step returns.

* **Ramp.**  ``s = min(1, step / ramp_steps)``: the programmed rest lengths go linearly from the flat
  reference (s = 0) to the programmed state (s = 1), then hold.
* **Ramp length.**  ``ramp_steps: auto`` (default) ramps over ``max(MIN_RAMP_STEPS, RAMP_PERIODS *
  T_bend / dt)`` steps, with ``T_bend`` the period of the slowest bending mode of a free plate of the
  domain's size (``bending_period``): the sheet must have time to lift out of plane while the
  actuation compresses it, or it wrinkles at the mesh scale and stalls.  Measured (FIRE, dt_safety
  1.2): ramps of 0.022-0.032 periods stall (h = 0.001 at edge 0.04, h = 0.005 at edge 0.02), 0.056-0.097
  converge (h = 0.01 and 0.005 at edge 0.02); thinner sheets have longer periods (``T_bend ~ 1 / h``).
  The Newton finish uses the same ramp.  Measured: on spirals.yaml ramps of 0 / 400 / 1000 / 1800 / 3666
  steps (0.1 periods) took 78 / 62 / 51 / 53 / 48 Newton iterations to the same minimum (a shorter ramp
  would save ~4 s there), but the thin sheet of scenes/stability/thin.yaml (h = 0.001) lands in metastable
  states after shorter ramps: energy 3.88e-8 after 0.05 periods and 2.33e-8 after 0.03, against 1.135e-8
  after 0.1 (the dynamic path's 1.137e-8): the ramp must let the sheet lift out of plane, whatever finishes.
* **Time step.**  ``stable_dt(model)`` bounds the largest eigenvalue of ``M^-1 K`` per vertex by
  Gershgorin's theorem (spring axial stiffness ``spring_c / L^2``; hinge stiffness ``2 w grad(theta)
  grad(theta)^T`` with ``|grad theta|`` from the triangle heights) and returns ``2 / omega_max``;
  the run uses ``dt_safety`` times that.
* **Damping.**  ``fire`` (default): FIRE (Bitzek et al., PRL 97, 170201, 2006) -- velocities are mixed
  towards the force direction while the power ``F . v`` stays positive, the step grows up to the stable
  step, and velocities are zeroed when the power turns negative.  ``kinetic``: kinetic damping (zero the
  velocities at every peak of kinetic energy).  ``viscous``: fixed rate ``gamma`` (default: twice the
  lowest bending frequency estimate of a free plate of the domain's size).
* **Convergence** (only at s = 1): ``max_i |f_i| / (mu h edge) < tol_force`` and
  ``kinetic / (mu h area) < tol_kinetic``, with ``edge`` the mean reference edge length and ``area`` the
  reference area: the residual is a force per element in units of the force a unit strain gives.
* **Guard.**  A non-finite scalar, a kinetic energy above ``10 mu h area`` (velocities of the order of
  the sound speed) or a force above 1e6 of the scale stops the run with ``reason = "blowup"`` and the
  last good state (checked every ``every`` steps).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Callable, List, Optional, Sequence, Tuple

import numpy as np

from morphsim.sim import terms
from morphsim.sim.model import Model
from morphsim.sim.scales import bending_omega, bending_period, scales, sliver_aspects, stable_dt, state_dt

__all__ = ["max_dt", "finish_only", "SolveResult", "Frame", "solve", "stalled", "max_steps_message",
           "auto_ramp_steps"]

# FIRE parameters (Bitzek et al. 2006)
FIRE_NMIN = 5
FIRE_FINC = 1.1
FIRE_FDEC = 0.5
FIRE_ALPHA0 = 0.1
FIRE_FALPHA = 0.99










@dataclass
class Frame:
    """What observers see every ``every`` steps and at the end."""

    step: int
    time: float
    s: float
    dt: float
    x: np.ndarray
    residual: float
    kinetic: float
    final: bool = False
    phase: str = "dynamic"               # dynamic | newton
    energies: Optional[tuple] = None     # (stretch, bend) at x when the driver has them (Newton frames)
    #: (lower, upper) the slides' vertical forces on the sheet with the penalties of this frame (Newton
    #: frames of a model with slides; the finish stiffens them), or None
    slide_forces: Optional[tuple] = None


@dataclass
class SolveResult:
    x: np.ndarray
    v: np.ndarray
    steps: int
    time: float
    converged: bool
    reason: str            # converged | max_steps | ramp_too_long | blowup | interrupted | (Newton) max_iter, no_descent
    residual: float
    kinetic: float
    dt_stable: float
    wall_s: float
    ramp_steps: int = 0
    rescue: Optional[dict] = None      # set when FIRE stalled in a limit cycle and viscous damping took over
    message: str = ""
    history: List[dict] = field(default_factory=list)
    phases: dict = field(default_factory=dict)       # steps and seconds per phase (dynamic, newton)
    energy_history: List[float] = field(default_factory=list)   # total energy of the last finish iterations


MIN_RAMP_STEPS = 2000
#: ``finish: newton`` with ``finish_after: auto`` hands over at the end of the ramp (AUTO_SETTLE steps at full
#: actuation).  Measured (Intel Xeon, 2 cores; Newton iterations ~0.2 s, dynamic steps ~2.3 ms on 20k
#: triangles): spirals.yaml from the ramp's end 48 iterations, after 1000 more steps 44, after 1534 (where
#: the residual's decay had halved its rate, the former rule) 44; cone.yaml 11 iterations from the ramp's
#: end, 6 after 400 more steps: the settling steps cost what they save or more.
AUTO_SETTLE = 0
STATE_CHECK_EVERY = 50          # steps between state stiffness bounds (neo-Hookean only)
#: FIRE hands over to viscous damping when the residual stalls at full actuation above RESCUE_RESIDUAL while
#: the kinetic energy (units mu h area) stays above RESCUE_KINETIC: a limit cycle around a crumple, not a
#: plateau of a slow approach.  Measured: crumpled cycles at residual 0.16-0.3 with kinetic 6e-4 - 8.5e-4;
#: plateaus of converging scenes (spirals, anticone_spirals, spiral_circle_bisector) at residual 2e-4 -
#: 4e-3 with kinetic 1e-5 - 4.5e-5, where handing over made them slower (51567 -> 108221 steps).
RESCUE_KINETIC = 2e-4
RESCUE_RESIDUAL = 1e-2
RESCUE_MIN_LOGS = 20            # logged frames at s = 1 before a stall is judged
RAMP_PERIODS = 0.1






def viscous_gamma(model: Model, settings: dict) -> float:
    """Rate of ``damping: viscous``: ``solver.viscous``, by default twice the slowest bending frequency."""
    return settings["viscous"] if settings["viscous"] is not None else 2.0 * bending_omega(model)


def max_dt(model: Model, settings: dict, dt_stable: Optional[float] = None) -> float:
    """The largest time step of a run: ``dt_safety`` times :func:`stable_dt` (``dt_stable`` when given; and
    at most the stable step over sqrt(2) under kinetic damping)."""
    dt_stable = stable_dt(model) if dt_stable is None else dt_stable
    dt_max = settings["dt_safety"] * dt_stable
    if settings["damping"] == "kinetic":
        # after each velocity reset the next step is gradient descent, stable only below sqrt(2)/omega_max
        # (measured: kinetic damping flip-flops at dt_safety 1.2 and converges at 0.7)
        dt_max = min(dt_max, dt_stable / math.sqrt(2.0))
    return dt_max


def auto_ramp_steps(model: Model, dt: float) -> int:
    """Ramp length for ``ramp_steps: auto``: ``RAMP_PERIODS`` slowest bending periods at step ``dt``, at
    least ``MIN_RAMP_STEPS``."""
    return max(MIN_RAMP_STEPS, int(math.ceil(RAMP_PERIODS * bending_period(model) / dt)))


def stalled(history: Sequence[dict], window: float = 0.25, factor: float = 0.7,
            min_logs: int = 8) -> Optional[tuple]:
    """``(median before, median in the last window)`` of the residual at full actuation (entries with
    ``held``: after the ramp of a stage) when the median
    over the last ``window`` of the logged s = 1 history is above ``factor`` times the median over the
    window before it (stalled, not slow: FIRE restarts make the residual noisy, hence medians); ``None``
    when it is still falling or there are fewer than ``min_logs`` logged entries at s = 1."""
    res = np.array([h["residual"] for h in history if h.get("held", h["s"] >= 1.0)])
    if len(res) < min_logs:
        return None
    k = max(2, int(round(window * len(res))))
    before, recent = float(np.median(res[-2 * k:-k])), float(np.median(res[-k:]))
    return (before, recent) if recent > factor * before else None




#: the programmed metric makes slivers when its largest aspect ratio exceeds this multiple of the flat mesh's
SLIVER_FACTOR = 10.0


def ramp_too_long_message(model: Model, ramp: int, dt: float, max_steps: int, aspects: tuple) -> str:
    """What to tell the user when the automatic ramp alone needs more steps than ``max_steps`` because the
    programmed metric turns triangles into slivers (their bending stiffness ~ 1 / height^2 sets the step)."""
    a1, a0 = aspects
    return (f"the automatic ramp needs {ramp} steps at the stable step {dt:.3g}, more than solver.max_steps "
            f"({max_steps}): the programmed metric makes slivers of some triangles (longest edge / height up to "
            f"{a1:.3g}, against {a0:.3g} in the flat mesh), and their bending stiffness sets the step.  This "
            "mesh cannot carry such a contraction: fit it to the programmed metric (mesh.fit: programmed, or "
            "auto, the default), use a milder contraction (lambda_par closer to 1), or set solver.ramp_steps "
            "and raise solver.max_steps to run it anyway")


def max_steps_message(history, max_steps, residual, kinetic, tol_f, tol_k, ramp=None) -> str:
    """What to tell the user when the step limit is reached: stalled (more steps will not help) or
    still falling (raise the limit)."""
    head = (f"not converged after {max_steps} steps (residual {residual:.3g} vs tol_force {tol_f:g}, kinetic "
            f"{kinetic:.3g} vs tol_kinetic {tol_k:g})")
    st = stalled(history)
    if st is not None:
        return (f"{head}: stalled, the residual's median went from {st[0]:.3g} to {st[1]:.3g} over the last "
                "quarter of the run, so more steps will not help; try "
                + (f"a longer solver.ramp_steps (now {ramp}: a thin sheet wrinkles when actuated too fast), "
                   if ramp is not None else "")
                + "precision f64, model.stretch: neo_hookean for strong contraction, a finer mesh.edge, "
                "or a larger solver.tol_force if this residual is acceptable")
    return f"{head}: the residual is still falling; raise solver.max_steps or --steps"


class _Damping:
    """The damping of the dynamic phase and the time step it controls: ``fire`` (adaptive step, velocity
    mixing, reset on negative power), ``kinetic`` (reset at each peak of kinetic energy) or ``viscous``
    (rate ``gamma``).  FIRE in a limit cycle hands over to viscous damping (:meth:`check_rescue`)."""

    def __init__(self, model: Model, settings: dict, dt_max: float):
        self.model, self.settings = model, settings
        self.mode = settings["damping"]
        self.dt_max = dt_max
        self.dt = 0.5 * dt_max if self.mode == "fire" else dt_max
        self.gamma = viscous_gamma(model, settings) if self.mode == "viscous" else 0.0
        self.alpha, self.npos, self.ke_prev = FIRE_ALPHA0, 0, 0.0
        self.rescue: Optional[dict] = None

    def after_step(self, backend, ke: float, power: float, f2: float, v2: float):
        if self.mode == "fire":
            if power > 0.0:
                self.npos += 1
                if self.npos > FIRE_NMIN:
                    self.dt = min(self.dt * FIRE_FINC, self.dt_max)
                    self.alpha *= FIRE_FALPHA
                if f2 > 0.0:
                    backend.mix(self.alpha, self.alpha * math.sqrt(v2 / f2))
            else:
                self.npos = 0
                self.dt = max(self.dt * FIRE_FDEC, 0.02 * self.dt_max)
                self.alpha = FIRE_ALPHA0
                backend.zero_velocity()
        elif self.mode == "kinetic":
            if ke < self.ke_prev:
                backend.zero_velocity()
                ke = 0.0
            self.ke_prev = ke

    def cap(self, dt_here: float):
        """Lower the largest step to ``dt_here`` (a bound at the current state)."""
        if dt_here < self.dt_max:
            self.dt_max = dt_here
            self.dt = min(self.dt, dt_here)

    def check_rescue(self, history: List[dict], step: int, residual: float):
        """FIRE in a limit cycle at full actuation -- the sheet keeps moving (kinetic ~1e-3) but the residual
        no longer falls -- switches to fixed viscous damping, which relaxes such states (measured)."""
        if self.mode != "fire":                      # after a rescue damping is "viscous"
            return
        st = stalled(history, min_logs=RESCUE_MIN_LOGS)
        ke_med = float(np.median([h["kinetic"] for h in history[-4:]]))
        if st is not None and ke_med > RESCUE_KINETIC and st[1] > RESCUE_RESIDUAL:
            self.rescue = {"step": step, "residual": residual, "kinetic": ke_med}
            self.mode = "viscous"
            self.gamma = viscous_gamma(self.model, self.settings)
            self.dt = self.dt_max

    def rescue_note(self) -> str:
        r = self.rescue
        return (f"FIRE stalled in a limit cycle at step {r['step']} (residual {r['residual']:.3g}, kinetic "
                f"{r['kinetic']:.3g}); switched to viscous damping (gamma {self.gamma:.3g})")


def _ramp_too_long(backend, model, settings, x, ramp, dt_max, dt_stable) -> Optional[SolveResult]:
    """The result of a run whose automatic ramp exceeds ``max_steps`` because the programmed metric makes
    slivers of the triangles (stopped at once, with the reason), else None."""
    max_steps = int(settings["max_steps"])
    if settings["ramp_steps"] != "auto" or ramp <= max_steps:
        return None
    aspects = sliver_aspects(model)
    if aspects[0] <= SLIVER_FACTOR * aspects[1]:
        return None
    # measured: lambda_par 0.3 on an off-centre spiral, edge 0.04 (aspect 1.35e3 against 3.46 flat) asked
    # for a 20.9M-step ramp and spent its 60000 steps at s = 0.003, then said "still falling; raise max_steps"
    backend.set_state(x, np.zeros_like(x))
    return SolveResult(x=x, v=np.zeros_like(x), steps=0, time=0.0, converged=False, reason="ramp_too_long",
                       residual=math.inf, kinetic=0.0, dt_stable=dt_stable, wall_s=0.0, ramp_steps=ramp,
                       message=ramp_too_long_message(model, ramp, dt_max, max_steps, aspects),
                       phases={"dynamic": {"steps": 0, "wall_s": 0.0}})


def _unstable(ke, power, f2, v2, fmax, kinetic, residual) -> bool:
    """The blow-up guard: a non-finite scalar, a kinetic energy above 10 mu h area, a force above 1e6."""
    return not all(math.isfinite(q) for q in (ke, power, f2, v2, fmax)) or kinetic > 10.0 or residual > 1e6


def solve(backend, model: Model, settings: dict, x0: np.ndarray, every: int = 100,
          observers: Sequence[Callable[[Frame], None]] = (), progress: Optional[Callable[[Frame], None]] = None,
          v0: Optional[np.ndarray] = None, s_range: Tuple[float, float] = (0.0, 1.0)) -> SolveResult:
    """Relax ``x0`` under the ramped actuation.  ``settings``: the scene's ``solver`` mapping; ``s_range``:
    the actuation ramps from its first to its second value (a stage of a staged actuation; the automatic
    ramp's length scales with the span) and the sheet relaxes at the second."""
    s_from, s_to = float(s_range[0]), float(s_range[1])
    sc = scales(model)
    dt_stable = stable_dt(model)
    damp = _Damping(model, settings, max_dt(model, settings, dt_stable))
    finish = settings.get("finish", "dynamic")
    ramp = (auto_ramp_steps(model, damp.dt_max) if settings["ramp_steps"] == "auto"
            else int(settings["ramp_steps"]))
    if settings["ramp_steps"] == "auto" and (s_from, s_to) != (0.0, 1.0):
        ramp = max(1, int(math.ceil(ramp * abs(s_to - s_from))))
    max_steps, tol_f, tol_k = int(settings["max_steps"]), settings["tol_force"], settings["tol_kinetic"]
    settle = AUTO_SETTLE if settings.get("finish_after", "auto") == "auto" else int(settings["finish_after"])
    state_checks = any(hasattr(t, "state_stiffness_rows") for t in terms.active(model))   # stiffness grows with the state (state_dt)
    x = np.asarray(x0, dtype=np.float64)
    early = _ramp_too_long(backend, model, settings, x, ramp, damp.dt_max, dt_stable)
    if early is not None:
        return early
    backend.set_state(x, np.zeros_like(x) if v0 is None else v0)
    good_x = x.copy()
    t_sim, t0, last_progress = 0.0, time.perf_counter(), 0.0
    reason, message = "max_steps", ""
    residual = kinetic = math.inf
    history: List[dict] = []
    step, s = 0, 0.0
    try:
        for step in range(1, max_steps + 1):
            s = s_to if ramp <= 0 else s_from + (s_to - s_from) * min(1.0, step / ramp)
            held = ramp <= 0 or step >= ramp
            ke, power, f2, v2, fmax = (float(q) for q in backend.step(s, damp.dt, damp.gamma))
            t_sim += damp.dt
            residual, kinetic = fmax / sc["force"], ke / sc["energy"]
            if _unstable(ke, power, f2, v2, fmax, kinetic, residual):
                reason = "blowup"
                message = (f"the run became unstable at step {step} (kinetic {kinetic:.3g}, residual "
                           f"{residual:.3g}); the last good state is kept. Lower solver.dt_safety (now "
                           f"{settings['dt_safety']}), lengthen solver.ramp_steps (now {ramp}) or refine mesh.edge")
                break
            damp.after_step(backend, ke, power, f2, v2)
            if held and residual < tol_f and kinetic < tol_k:
                reason = "converged"
                break
            if finish == "newton" and held and step - max(ramp, 0) >= settle:
                reason = "handover"
                break
            if state_checks and step % STATE_CHECK_EVERY == 0:
                # the neo-Hookean membrane stiffens as triangles are compressed below their rest area: the
                # rest bound alone let lambda_par 0.45 blow up (measured); bound the step at this state
                damp.cap(settings["dt_safety"] * state_dt(model, backend.get_state()[0], s))
            if step % every == 0:
                fr = Frame(step=step, time=t_sim, s=s, dt=damp.dt, x=backend.get_state()[0], residual=residual,
                           kinetic=kinetic)
                good_x = fr.x
                history.append({"step": step, "time": t_sim, "s": s, "residual": residual, "kinetic": kinetic,
                                "held": held})
                for ob in observers:
                    ob(fr)
                if held:
                    damp.check_rescue(history, step, residual)
            if progress is not None and time.perf_counter() - last_progress > 0.5:
                last_progress = time.perf_counter()
                progress(Frame(step, t_sim, s, damp.dt, backend.get_state()[0], residual, kinetic))
    except KeyboardInterrupt:
        reason = "interrupted"
        message = f"interrupted at step {step}; the state reached so far is written"

    xs, vs = backend.get_state()
    phases = {"dynamic": {"steps": step, "wall_s": time.perf_counter() - t0}}
    energy_history: List[float] = []
    if reason == "blowup":
        xs, vs = good_x, np.zeros_like(good_x)
    elif reason == "max_steps":
        message = max_steps_message(history, max_steps, residual, kinetic, tol_f, tol_k, ramp)
    elif finish == "newton" and reason in ("converged", "handover"):
        xs, vs, reason, residual, kinetic, message, phases["newton"], energy_history = _finish_newton(
            backend, model, settings, xs, step, t_sim, damp.dt, observers, progress, s=s_to)
    if damp.rescue is not None:
        message = f"{damp.rescue_note()}; {message}" if message else damp.rescue_note()
    result = SolveResult(x=xs, v=vs, steps=step, time=t_sim, converged=reason == "converged", reason=reason,
                         residual=residual, kinetic=kinetic, dt_stable=dt_stable,
                         wall_s=time.perf_counter() - t0, message=message, history=history, ramp_steps=ramp,
                         rescue=damp.rescue, phases=phases, energy_history=energy_history)
    fr = Frame(step=step + phases.get("newton", {}).get("iterations", 0), time=t_sim, s=s, dt=damp.dt, x=xs,
               residual=residual, kinetic=kinetic, final=True, phase="newton" if "newton" in phases else "dynamic")
    for ob in observers:
        ob(fr)
    return result


def finish_only(model: Model, settings: dict, x0: np.ndarray, observers: Sequence[Callable[[Frame], None]] = (),
                progress: Optional[Callable[[Frame], None]] = None, step0: int = 0, t0: float = 0.0,
                s: float = 1.0, backend=None, remake: Optional[Callable] = None) -> SolveResult:
    """The Newton finish alone, at actuation ``s``, from ``x0`` (an actuated shape: a coarser mesh's result
    carried over, :mod:`morphsim.pipeline.coarse`): energies and forces from ``backend`` (float64 kernels on
    ``model``, left at the finished state), or from the backends ``remake()`` makes (the finish releases its
    backend while it factorises and makes it again: :class:`~morphsim.solvers.newton.BackendEnergy`), or the
    NumPy terms where both are None.  Frames count on from ``step0`` at simulated time ``t0``."""
    t = time.perf_counter()
    from morphsim.solvers.newton import LAM_DEC_LOCAL, STEP_CAP

    x, v, reason, residual, kinetic, message, info, energies = _finish_newton(
        backend, model, settings, np.asarray(x0, dtype=np.float64), step0, t0, 0.0, observers, progress, s=s,
        remake=remake, lam_dec=LAM_DEC_LOCAL, step_cap=STEP_CAP)
    result = SolveResult(x=x, v=v, steps=0, time=t0, converged=reason == "converged", reason=reason,
                         residual=residual, kinetic=kinetic, dt_stable=stable_dt(model),
                         wall_s=time.perf_counter() - t, message=message, phases={"newton": info},
                         energy_history=energies)
    fr = Frame(step=step0 + info["iterations"], time=t0, s=s, dt=0.0, x=x, residual=residual, kinetic=kinetic,
               final=True, phase="newton", energies=tuple(info["parts"]))
    for ob in observers:
        ob(fr)
    return result


#: the finish's contact rounds: while a vertex is deeper than the stated penetration, the penalties grow by
#: ``CONTACT_MARGIN (depth / stated)^2`` (the cubic penalty's force ``k d^2`` then holds the same load at
#: ``1 / sqrt(CONTACT_MARGIN)`` of the stated depth) and Newton runs again from the state reached
CONTACT_ROUNDS = 6
CONTACT_MARGIN = 2.0


def contact_rounds(model, nr, s, settings, make_callback, newton_options):
    """``(model, newton result, rounds)``: the finish's contact rounds (:data:`CONTACT_ROUNDS`) on a model
    with a stated penetration (``model.contact_depth``); ``rounds`` lists each round's depth before and its
    penalty factor (empty where the first finish already met the bound or did not converge).
    ``make_callback(model, energy)``: the Newton callback for a round's model."""
    from dataclasses import replace

    from morphsim.solvers.energies import NumpyEnergy
    from morphsim.solvers.newton import newton

    rounds = []
    if not model.has_contact or not model.contact_depth:
        return model, nr, rounds
    for _ in range(CONTACT_ROUNDS):
        depth = model.deepest_penetration(nr.x, s)
        if not nr.converged or depth <= model.contact_depth:
            break
        f = CONTACT_MARGIN * (depth / model.contact_depth) ** 2
        model = replace(model, table_k=model.table_k * f, slide_k=model.slide_k * f)
        ev = NumpyEnergy(model)
        nr = newton(model, nr.x, s, tol=settings["finish_tol"], max_iter=settings["finish_max_iter"],
                    callback=make_callback(model, ev), energy=ev, **newton_options)
        rounds.append({"depth": depth, "factor": f, "iterations": nr.iterations, "reason": nr.reason})
    return model, nr, rounds


def _finish_newton(backend, model, settings, x, step, t_sim, dt, observers, progress, s=1.0, remake=None,
                   **newton_options):
    """The second-order finish (``morphsim.solvers.newton.newton``) from ``x``; observers see one frame per accepted
    iteration (``phase = "newton"``, steps counted on from ``step``).  ``backend``: the run's kernels (their
    energies and forces when float64, and they are left at the finished state), or None (NumPy terms);
    ``remake``: a function making float64 kernels in its place (:func:`finish_only`)."""
    from morphsim.solvers.energies import BackendEnergy, NumpyEnergy, force_residual
    from morphsim.solvers.newton import newton
    from morphsim.sim.terms import assembly

    sc = scales(model)
    # energies and forces from the run's own kernels when they are float64 (the acceptance test compares
    # energies to ~1e-14); the NumPy terms otherwise
    ev = (BackendEnergy(remake=remake) if remake is not None else
          BackendEnergy(backend) if backend is not None and backend.precision == "f64" else NumpyEnergy(model))

    def make_callback(m, energy):
        def callback(it, xi, r, E):
            forces = m.slide_forces(xi, s) if m.slide_k and observers else None
            fr = Frame(step=step + it, time=t_sim, s=s, dt=dt, x=xi, residual=r, kinetic=0.0, phase="newton",
                       energies=tuple(energy.parts(xi, s)) if observers else None, slide_forces=forces)
            for ob in observers:
                ob(fr)
            if progress is not None:
                progress(fr)
        return callback

    nr = newton(model, x, s, tol=settings["finish_tol"], max_iter=settings["finish_max_iter"],
                callback=make_callback(model, ev), energy=ev, **newton_options)
    model, nr, rounds = contact_rounds(model, nr, s, settings, make_callback, newton_options)
    if rounds:
        ev = NumpyEnergy(model)
    # the residual of the backend's own forces and of the NumPy terms at the finished state (two routes; the
    # backend's penalties are the soft ones after contact rounds: no backend residual then)
    backend_residual = None
    if remake is not None and not rounds:
        backend = ev.backend
    if backend is not None and not rounds:
        backend.set_state(nr.x, np.zeros_like(nr.x))
        backend_residual = force_residual(backend.forces(s), sc["force"])
    # the terms' residual is the finish's own when it ran on the terms
    terms_residual = (nr.residual if isinstance(ev, NumpyEnergy)
                      else force_residual(assembly.gradient(model, nr.x, s), sc["force"]))
    info = {"iterations": nr.iterations, "wall_s": nr.wall_s, "factorisations": nr.factorisations,
            "indefinite_factorisations": nr.indefinite, "rejected_steps": nr.rejected,
            "backtracked_steps": nr.backtracked, "capped_steps": nr.capped, "convexified_steps": nr.convexified,
            "negative_curvature_steps": nr.negative_curvature,
            "linear_solver": nr.solver,
            "cg_steps": nr.reused, "cg_iterations": nr.cg_iterations,
            "timings_s": {k: round(v, 3) for k, v in nr.timings.items()},
            "residual": nr.residual, "backend_residual": backend_residual, "terms_residual": terms_residual,
            "energy": nr.energy, "parts": list(ev.parts(nr.x, s)),
            "reason": nr.reason}
    if model.has_contact:
        info["contact"] = {"table_k": model.table_k, "slide_k": model.slide_k, "rounds": rounds}
    energies = [h["energy"] for h in nr.history[-6:]]
    info["energy_decrease_last"] = [float(a - b) for a, b in zip(energies[:-1], energies[1:])]
    reason = "converged" if nr.converged else nr.reason
    return nr.x, np.zeros_like(nr.x), reason, nr.residual, 0.0, nr.message, info, energies
