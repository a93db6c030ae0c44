"""Command line: ``morphsim scene FILE [--out DIR] [--backend NAME] [--steps N] [--start RESULT.vtu] [--no-record]``;
``morphsim validate FILE``; ``morphsim check-scenes [NAMES...] [--edge E]`` (the validation table,
:mod:`morphsim.validation.check_scenes`); ``morphsim design FILE [--out DIR] [--edge E]`` (inverse design verified
by simulation, :mod:`morphsim.design.command`); ``morphsim sweep SWEEP.yaml`` / ``morphsim sweep report DIR``
(:mod:`morphsim.sweep.engine`); ``morphsim examples`` (the shipped example scenes, :mod:`morphsim.io.examples`);
``morphsim schema scene|sweep|design`` (the files' JSON Schemas, :mod:`morphsim.scene.schema`).
A FILE that does not exist may name a shipped example (``morphsim scene spirals``).

Exit status: 0 converged with the strain within the bar, 1 ran but did not converge (step limit, blow-up,
interrupt) or reached an equilibrium whose strain exceeds the bar (0.003), 2 bad input.  Bad input is handled
in one place, :func:`main`: any :class:`~morphsim.base.errors.MorphsimError` of any subcommand (and a file
that cannot be read or written) is ``morphsim: error: <message>`` on stderr and exit status 2, no traceback.
"""
from __future__ import annotations

import argparse
import sys
import time

__all__ = ["build_parser", "main", "schema_text", "SCHEMAS"]

#: whether the progress display left the cursor in the middle of a line (an error message starts a new one)
_LINE_OPEN = [False]


def build_parser() -> argparse.ArgumentParser:
    """The ``morphsim`` argument parser with every subcommand (imports no solver, no Dask); its choices are
    the scene schema's allowed names (:mod:`morphsim.scene.parse`, read from their registries)."""
    from morphsim.scene.parse import BACKENDS, DEVICES, FINISHES, PRECISIONS

    p = argparse.ArgumentParser(prog="morphsim", description="Simulate stitched patterns of shape change in active sheets.")
    sub = p.add_subparsers(dest="command", required=True)
    s = sub.add_parser("scene", help="run a YAML scene: flat sheet -> actuated surface")
    s.add_argument("file", help="scene file (YAML), e.g. scenes/spirals.yaml, or a shipped example's name (spirals)")
    s.add_argument("--out", help="output folder (default: output.dir, or out/<scene name>)")
    s.add_argument("--backend", choices=BACKENDS, help="kernel backend (default: solver.backend)")
    s.add_argument("--device", choices=DEVICES, help="device (default: solver.device)")
    s.add_argument("--precision", choices=PRECISIONS, help="floating point precision (default: solver.precision)")
    s.add_argument("--threads", type=int, help="CPU threads (Taichi; default: all)")
    s.add_argument("--finish", choices=FINISHES,
                   help="solver.finish: the second-order finish after the ramp (default) or dynamic relaxation only")
    s.add_argument("--steps", type=int, help="step limit (default: solver.max_steps)")
    s.add_argument("--start", metavar="RESULT.vtu",
                   help="start from an earlier result (its final.vtu, e.g. of a coarser mesh), interpolated onto "
                        "this mesh and relaxed at full actuation (no ramp)")
    s.add_argument("--no-record", action="store_true", help="do not write the Rerun recording")
    s.add_argument("--quiet", action="store_true", help="no progress display")
    v = sub.add_parser("validate", help="check a scene file without running it")
    v.add_argument("file", help="scene file (YAML) or a shipped example's name")
    sub.add_parser("examples", help="list the shipped example scenes (run one: morphsim scene NAME)")
    from morphsim.validation.check_scenes import add_arguments

    add_arguments(sub.add_parser("check-scenes", help="run scenes and compare them with the exact references and "
                                 "crease_gc (the validation table)"))
    from morphsim.sweep.engine import add_arguments as sweep_arguments

    sweep_arguments(sub.add_parser("sweep", help="run a family of scenes (a sweep file) locally or on a Dask "
                                   "cluster; 'sweep report DIR' draws its figures"))
    from morphsim.design.command import add_arguments as design_arguments

    design_arguments(sub.add_parser("design", help="design a pattern for a target surface or crease, run it and "
                                    "report the distance to the target (a design file or a kind: designed scene)"))
    sub.add_parser("schema", help="print the JSON Schema of scene, sweep or design files (for editors: "
                   "morphsim schema scene > scene.schema.json)").add_argument("kind", choices=tuple(SCHEMAS))
    return p


#: ``morphsim schema KIND``: the function building each file kind's JSON Schema (``module:function``)
SCHEMAS = {"scene": "morphsim.scene.schema:scene_schema", "sweep": "morphsim.sweep.schema:sweep_schema",
           "design": "morphsim.design.schema:design_schema"}


def schema_text(kind: str) -> str:
    """The JSON text of the schema of ``kind`` (a key of :data:`SCHEMAS`), as printed and as shipped in
    ``morphsim/io/schemas/<kind>.schema.json`` (``tools/make_schemas.py``)."""
    import importlib

    from morphsim.scene.schema import dump

    module, func = SCHEMAS[kind].split(":")
    return dump(getattr(importlib.import_module(module), func)())


def _schema(args) -> int:
    sys.stdout.write(schema_text(args.kind))
    return 0


def _progress_line(fr, p95):
    if fr.phase == "newton":
        return (f"\r  finish (Newton)  iteration {fr.step:8d}  residual {fr.residual:9.3e}  "
                f"strain p95 {p95:8.2e}" + " " * 24)
    ramp = f"ramp {100 * fr.s:5.1f}%"
    return (f"\r  {ramp}  step {fr.step:8d}  residual {fr.residual:9.3e}  kinetic {fr.kinetic:9.3e}  "
            f"strain p95 {p95:8.2e}  dt {fr.dt:8.2e}")


def _examples(args) -> int:
    from morphsim.io.examples import EXAMPLES_DIR, examples

    found = examples()
    width = max(len(e.name) for e in found)
    for e in found:
        print(f"{e.name:<{width}}  {e.summary}")
    print(f"\n{len(found)} examples in {EXAMPLES_DIR}; run one with morphsim scene NAME "
          "(design/NAME: morphsim design, sweeps/NAME: morphsim sweep), outputs in ./out/<name>")
    return 0


def _check_scenes(args) -> int:
    from morphsim.validation.check_scenes import run

    return run(args)


def _sweep(args) -> int:
    from morphsim.sweep.engine import main as sweep_main

    return sweep_main(args)


def _design(args) -> int:
    from morphsim.design.command import main as design_main

    return design_main(args)


def _load(args):
    """The scene of ``morphsim scene`` / ``validate`` with the command line's solver overrides."""
    from morphsim.base.errors import SceneError
    from morphsim.io.examples import resolve
    from morphsim.scene.parse import load_scene

    args.file = resolve(args.file, "scene file", SceneError)
    scene = load_scene(args.file)
    if args.command == "validate":
        return scene
    over = {k: getattr(args, k) for k in ("backend", "device", "precision", "threads", "finish") if getattr(args, k) is not None}
    if args.steps is not None:
        if args.steps < 1:
            raise SceneError(f"--steps = {args.steps}: must be >= 1")
        over["max_steps"] = args.steps
    if args.start is not None:
        over["ramp_steps"] = 0          # the start is an actuated shape: no ramp from flat
    return scene.with_overrides(solver=over)


def _validate(args) -> int:
    scene = _load(args)
    print(f"{args.file}: valid scene {scene.name!r}")
    return 0


def _scene(args) -> int:
    scene = _load(args)
    from morphsim.pipeline.run import run_scene

    quiet = args.quiet or not sys.stderr.isatty()
    last = [0.0]

    def progress(fr, p95):
        if quiet:
            now = time.perf_counter()
            if now - last[0] < 10.0:
                return
            last[0] = now
            print(_progress_line(fr, p95).strip(), file=sys.stderr, flush=True)
        else:
            print(_progress_line(fr, p95), end="", file=sys.stderr, flush=True)
            _LINE_OPEN[0] = True

    def log(msg):
        print(("\n" if _LINE_OPEN[0] else "") + f"morphsim: {msg}", file=sys.stderr, flush=True)
        _LINE_OPEN[0] = False

    log(f"scene {scene.name!r} from {args.file}")
    asm = x0 = None
    if args.start is not None:
        from morphsim.pipeline.assemble import assemble
        from morphsim.io.restart import interpolate_shape, read_start

        start = read_start(args.start)
        asm = assemble(scene)
        size = float(asm.model.area_ref.sum()) ** 0.5
        x0, outside = interpolate_shape(start, asm.model.X, size)
        log(f"start: {args.start} ({len(start.X)} vertices) interpolated onto {len(x0)} vertices "
            f"({outside} outside its triangles extrapolated from the nearest ones); relaxed at full actuation")
    res = run_scene(scene, out_dir=args.out, record=False if args.no_record else None, progress=progress, log=log,
                    asm=asm, x0=x0)
    if _LINE_OPEN[0]:
        print(file=sys.stderr)
        _LINE_OPEN[0] = False
    _print_summary(res.summary, res.out_dir, scene, args.no_record)
    s = res.summary
    return 0 if s["converged"] and s.get("strain_ok", True) else 1


def _print_summary(s, out_dir, scene, no_record):
    st = s["strain"]
    print(f"{s['scene']}: {'converged' if s['converged'] else 'NOT converged (' + s['reason'] + ')'} after "
          f"{s['steps']} steps, {s['wall_s']:.1f} s wall ({s['backend']}, {s['device']}, {s['precision']}); "
          f"{s['vertices']} vertices, {s['triangles']} triangles")
    ph = s.get("phases") or {}
    if "coarse" in ph:
        c, cn, nw = ph["coarse"], ph.get("coarse_newton") or {}, ph["newton"]
        print(f"  phases: on a coarse mesh (edge {c['edge']:g}, {c['triangles']} triangles) dynamic "
              f"{ph['dynamic']['steps']} steps ({ph['dynamic']['wall_s']:.1f} s) and Newton {cn.get('iterations', 0)} "
              f"iterations ({cn.get('wall_s', 0.0):.1f} s); "
              + "".join(f"on edge {lv['edge']:g} ({lv['triangles']} triangles) Newton {lv['newton_iterations']} "
                        f"iterations ({lv['wall_s']:.1f} s); " for lv in c.get("finer_levels") or [])
              + f"on the scene's mesh Newton {nw['iterations']} iterations "
              f"({nw['wall_s']:.1f} s, {nw['factorisations']} factorisations)")
    elif "newton" in ph:
        nw = ph["newton"]
        print(f"  phases: dynamic {ph['dynamic']['steps']} steps ({ph['dynamic']['wall_s']:.1f} s), Newton "
              f"{nw['iterations']} iterations ({nw['wall_s']:.1f} s, {nw['factorisations']} factorisations)")
    print(f"  residual {s['residual']:.3e}; energy stretch {s['stretch_energy']:.4e}, bend {s['bend_energy']:.4e}")
    print(f"  strain outside blunted zones: rms {st['outside']['rms']:.2e}, p95 {st['outside']['p95']:.2e}, "
          f"max {st['outside']['max']:.2e}  (all triangles: rms {st['all']['rms']:.2e}, max {st['all']['max']:.2e})")
    print(f"  outputs in {out_dir}/: " + ", ".join(
        f for f, on in (("recording.rrd", s.get("recorded", True) and not no_record and scene.output['record']),
                        ("final.vtu", scene.output["vtu"]), ("series.pvd", scene.output.get("vtu_every")),
                        ("summary.json", True)) if on))
    if s["message"]:
        print(f"  {s['message']}")


_COMMANDS = {"scene": _scene, "validate": _validate, "examples": _examples, "check-scenes": _check_scenes,
             "sweep": _sweep, "design": _design, "schema": _schema}


def _os_message(exc: OSError) -> str:
    if exc.filename is not None:
        return f"{exc.filename!r}: {exc.strerror or exc}"
    return str(exc)


def main(argv=None) -> int:
    """Run one subcommand; its bad input (any ``MorphsimError``, a file it cannot read or write) is one line
    ``morphsim: error: <message>`` on stderr and exit status 2."""
    from morphsim.base.errors import MorphsimError

    args = build_parser().parse_args(argv)
    try:
        return _COMMANDS[args.command](args)
    except (MorphsimError, OSError) as exc:
        msg = _os_message(exc) if isinstance(exc, OSError) else str(exc)
        print(("\n" if _LINE_OPEN[0] else "") + f"morphsim: error: {msg}", file=sys.stderr, flush=True)
        _LINE_OPEN[0] = False
        return 2


if __name__ == "__main__":
    sys.exit(main())
