"""The one expression compiler of scene files: alpha_of_r, field directors, gel swellings, written in x, y, r
with a restricted set of names, compiled once and checked on the sheet."""
from __future__ import annotations
from typing import Tuple
import numpy as np
from morphsim.scene.values import fail


def _compile_expression(expr, path: str, variables: Tuple[str, ...], example: str):
    """The code of ``expr``, an expression in ``variables`` and the names of ``EXPR_NAMES`` (evaluated with
    no builtins); SceneError for anything else."""
    if not isinstance(expr, str) or not expr.strip():
        fail(path, expr, f"expected an expression in {' and '.join(variables)}, e.g. {example!r}")
    try:
        code = compile(expr, path, "eval")
    except SyntaxError as exc:
        fail(path, expr, f"not a valid expression ({exc.msg})")
    for name in code.co_names:
        if name not in variables and name not in EXPR_NAMES:
            fail(path, expr, f"unknown name {name!r}; allowed: {', '.join(variables)}, {', '.join(sorted(EXPR_NAMES))}")
    return code


def _evaluate(code, shape, **values):
    with np.errstate(all="ignore"):
        return np.broadcast_to(eval(code, {"__builtins__": {}}, dict(EXPR_NAMES, **values)), shape) * 1.0


def alpha_function(expr: str, path: str = "alpha_of_r"):
    """Compile an expression in ``r`` (numpy functions sin, cos, exp, sqrt, log, ... and pi) into a
    vectorised function of the radius.  Raises SceneError when it does not evaluate to finite angles."""
    code = _compile_expression(expr, path, ("r",), "r**1.5")

    def f(r, _code=code):
        r = np.asarray(r, dtype=np.float64)
        return _evaluate(_code, r.shape, r=r)

    if not np.all(np.isfinite(f(np.linspace(0.0, 10.0, 101)))):
        fail(path, expr, "must give a finite angle for every radius r >= 0")
    return f


def xy_function(expr: str, path: str):
    """Compile an expression in ``x`` and ``y`` (the names of :func:`alpha_function`, with ``atan2`` /
    ``arctan2`` and ``hypot``) into a vectorised function of the reference coordinates.  Raises SceneError
    when it uses other names or does not evaluate to finite values on the unit square."""
    code = _compile_expression(expr, path, ("x", "y"), "atan2(y, x) + 1.2")

    def f(x, y, _code=code):
        x, y = np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64)
        return _evaluate(_code, x.shape, x=x, y=y)

    _check_on_square(code, path, expr, "angle")
    return f


def _check_on_square(code, path: str, expr: str, what: str, with_r: bool = False):
    """SceneError unless the compiled expression in ``x``, ``y`` (and ``r = hypot(x, y)``) gives finite
    values on a 21 x 21 grid over [-1, 1]^2, shifted off the axes and the origin (where atan2 is
    undefined)."""
    g = np.linspace(-1.0, 1.0, 21) + 0.013
    X, Y = np.meshgrid(g, g)
    extra = {"r": np.hypot(X, Y)} if with_r else {}
    try:
        ok = np.all(np.isfinite(_evaluate(code, X.shape, x=X, y=Y, **extra)))
    except Exception as exc:                          # a wrong call such as atan2(x)
        fail(path, expr, f"does not evaluate ({type(exc).__name__}: {exc})")
    if not ok:
        fail(path, expr, f"must give a finite {what} at every point of the domain")


def xyr_code(expr, path):
    """Compile a swelling expression in ``x``, ``y`` and ``r``; SceneError when it uses other names or does
    not evaluate to finite values on [-1, 1]^2."""
    code = _compile_expression(expr, path, ("x", "y", "r"), "1 + 0.3 * r**2")
    _check_on_square(code, path, expr, "stretch", with_r=True)
    return code


def _on_points(code, center):
    """The compiled expression in x, y, r as a function of reference points ``(N, 2) -> (points, values)``."""
    cx, cy = (float(v) for v in center)

    def f(points):
        p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        x, y = p[:, 0], p[:, 1]
        return p, _evaluate(code, x.shape, x=x, y=y, r=np.hypot(x - cx, y - cy))

    return f


def swelling_function(expr: str, path: str, center=(0.0, 0.0)):
    """A gel's swelling expression as a function of reference points ``(N, 2) -> (N,)`` (the in-plane
    linear stretch; ``r`` is the distance from ``center``).  It raises SceneError naming ``path`` where a
    value is not finite and positive (called on the sheet's points when the metric is built)."""
    at = _on_points(xyr_code(expr, path), center)

    def lam(points):
        p, v = at(points)
        bad = ~(np.isfinite(v) & (v > 0))
        if np.any(bad):
            q = p[np.argmax(bad)]
            fail(path, expr, f"the swelling must be finite and > 0 on the sheet; it is {v[np.argmax(bad)]:.4g} at "
                  f"(x, y) = ({q[0]:.4g}, {q[1]:.4g})")
        return v

    return lam


def field_function(expr: str, path: str, center=(0.0, 0.0)):
    """An expression in ``x``, ``y`` and ``r`` (the distance from ``center``) as a function of reference points
    ``(N, 2) -> (N,)`` of any sign (a programmed curvature component, 1 / length); SceneError naming ``path``
    where a value on the sheet is not finite."""
    at = _on_points(xyr_code(expr, path), center)

    def f(points):
        p, v = at(points)
        if not np.all(np.isfinite(v)):
            q = p[np.argmax(~np.isfinite(v))]
            fail(path, expr, f"must be finite on the sheet; it is not at (x, y) = ({q[0]:.4g}, {q[1]:.4g})")
        return v

    return f


EXPR_NAMES = {k: getattr(np, k) for k in ("sin", "cos", "tan", "exp", "log", "sqrt", "arctan", "arctan2", "tanh",
                                           "cosh", "sinh", "abs", "minimum", "maximum", "hypot")}
