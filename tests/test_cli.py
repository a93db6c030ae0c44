"""The command line as a user types it: each subcommand in a fresh interpreter (``python -m morphsim ...``)
from an empty folder, its exit status and the files the README says it writes; bad input exits 2 with one
line and no traceback from every subcommand that takes a scene; check-scenes keeps the table of the scenes
run before one that fails."""
import csv
import json
import os
import pathlib
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
SCENES = ROOT / "scenes"
#: the message of the broken scene below, as every subcommand must print it
BAD_MESSAGE = "regions.R = [0.5, 0.0]: unknown pattern; defined: A"


def morphsim(cwd, *args, timeout=600):
    """``python -m morphsim ARGS`` in ``cwd`` (the checkout on the path, as after ``pip install -e .``)."""
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    return subprocess.run([sys.executable, "-m", "morphsim", *map(str, args)], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=timeout)


def ok(p):
    assert p.returncode == 0, f"exit {p.returncode}\n--- stdout\n{p.stdout[-3000:]}\n--- stderr\n{p.stderr[-3000:]}"
    assert "Traceback" not in p.stderr, p.stderr
    return p


def one_error(p, message):
    """Exit status 2, no traceback, and exactly one error line: ``morphsim: error: ...message``."""
    assert p.returncode == 2, f"exit {p.returncode}\n{p.stdout[-2000:]}\n{p.stderr[-2000:]}"
    assert "Traceback" not in p.stderr, p.stderr
    errors = [line for line in p.stderr.splitlines() if line.startswith("morphsim: error:")]
    assert len(errors) == 1, p.stderr
    assert errors[0].endswith(message), errors[0]
    assert p.stderr.strip().splitlines()[-1] == errors[0]


def _cone_copy(path, name):
    """scenes/cone.yaml under another name (the copy in ``path``)."""
    text = (SCENES / "cone.yaml").read_text(encoding="utf-8").replace("name: cone", f"name: {name}")
    assert f"name: {name}" in text
    path.write_text(text, encoding="utf-8")
    return path


@pytest.fixture
def bad_scene(tmp_path):
    """A designed scene (so that morphsim design takes it too) whose region names a pattern it lacks."""
    text = (SCENES / "designed_sphere.yaml").read_text(encoding="utf-8")
    p = tmp_path / "bad.yaml"
    p.write_text(text + "regions: {R: [0.5, 0.0]}\n", encoding="utf-8")
    return p


# ----------------------------------------------------------------------------------------------
# each subcommand from an empty folder
# ----------------------------------------------------------------------------------------------
def test_examples_lists_the_shipped_scenes_with_their_first_line(tmp_path):
    p = ok(morphsim(tmp_path, "examples"))
    lines = {line.split()[0]: line.split(None, 1)[1] for line in p.stdout.splitlines()[:-2] if line.strip()}
    first = (SCENES / "spirals.yaml").read_text(encoding="utf-8").splitlines()[0].lstrip("# ").strip()
    assert lines["spirals"] == first
    shipped = {f[:-5] for f in os.listdir(SCENES) if f.endswith(".yaml")}
    assert shipped <= set(lines)
    assert {"design/sphere", "design/crease", "sweeps/crease_vs_angle", "stability/thin"} <= set(lines)
    assert not any(name.startswith("data/") for name in lines)       # data files are not examples
    assert list(tmp_path.iterdir()) == []                            # lists, writes nothing


def test_validate_by_example_name_resolves_the_scenes_data_files(tmp_path):
    """``data_circle`` names ``data/circle_disc.vtu`` relative to its own file, not to the working folder."""
    p = ok(morphsim(tmp_path, "validate", "data_circle"))
    assert "valid scene 'data_circle'" in p.stdout
    assert os.path.samefile(p.stdout.split(":")[0], SCENES / "data_circle.yaml")
    ok(morphsim(tmp_path, "validate", "scenes/spirals.yaml"))        # the README's path works outside the checkout


def test_unknown_name_is_one_error_line(tmp_path):
    one_error(morphsim(tmp_path, "scene", "no_such_scene"),
              "scene file = 'no_such_scene': file not found; allowed: a YAML file, or the name of a shipped "
              "example (morphsim examples lists them)")
    one_error(morphsim(tmp_path, "check-scenes", "no_such_scene"),
              "a name in " + str(SCENES) + " or a shipped example (morphsim examples)")


def test_scene_by_name_writes_final_vtu_summary_and_recording(tmp_path):
    p = ok(morphsim(tmp_path, "scene", "cone", "--quiet"))
    out = tmp_path / "out" / "cone"
    for f in ("final.vtu", "summary.json", "recording.rrd"):
        assert (out / f).stat().st_size > 0, f
    s = json.loads((out / "summary.json").read_text())
    assert s["scene"] == "cone" and s["converged"] is True
    assert "cone: converged" in p.stdout and "outputs in out/cone/: recording.rrd, final.vtu, summary.json" in p.stdout


def test_scene_no_record_writes_no_recording(tmp_path):
    scene = _cone_copy(tmp_path / "coarse.yaml", "coarse_cone")
    text = scene.read_text().replace("mesh: {edge: 0.02}", "mesh: {edge: 0.1}")
    assert "mesh: {edge: 0.1}" in text
    scene.write_text(text)
    ok(morphsim(tmp_path, "scene", "coarse.yaml", "--no-record"))
    out = tmp_path / "out" / "coarse_cone"
    assert sorted(f.name for f in out.iterdir()) == ["final.vtu", "summary.json"]


def _crease_report(rep, p):
    assert (rep / "crease_flat_spirals_twinning.png").stat().st_size > 0
    rows = json.loads((rep / "validation.json").read_text())
    assert [r["scene"] for r in rows] == ["flat_spirals_twinning"] and rows[0]["converged"] is True
    assert rows[0]["png"] == "crease_flat_spirals_twinning.png"
    md = (rep / "validation.md").read_text()
    assert "| flat_spirals_twinning | yes |" in md and "(crease_flat_spirals_twinning.png)" in md
    assert f"wrote {os.path.join(os.path.relpath(rep, p.cwd), 'validation.md')}" in p.stdout


@pytest.mark.slow
def test_check_scenes_with_a_crease_picture_from_an_empty_folder(tmp_path):
    """The issue's command: the fig. 9 scene's picture goes to out/check-scenes, which did not exist when it
    was drawn (the run writes out/flat_spirals_twinning)."""
    p = ok(morphsim(tmp_path, "check-scenes", "flat_spirals_twinning"))
    p.cwd = tmp_path
    _crease_report(tmp_path / "out" / "check-scenes", p)
    assert (tmp_path / "out" / "flat_spirals_twinning" / "final.vtu").is_file()


def test_check_scenes_coarse_with_a_crease_picture_into_a_new_report_folder(tmp_path):
    p = ok(morphsim(tmp_path, "check-scenes", "flat_spirals_twinning", "--edge", "0.08", "--report-dir",
                    os.path.join("reports", "coarse")))
    p.cwd = tmp_path
    _crease_report(tmp_path / "reports" / "coarse", p)
    assert (tmp_path / "out" / "coarse-0.08" / "flat_spirals_twinning" / "final.vtu").is_file()


def test_check_scenes_keeps_the_rows_before_a_failing_scene(tmp_path):
    """Two scenes, the second's run fails (its output folder is a file): the first's row is in the table,
    the failure is a row of its own, exit status 1."""
    _cone_copy(tmp_path / "first.yaml", "first")
    _cone_copy(tmp_path / "second.yaml", "second")
    blocker = tmp_path / "out" / "coarse-0.1" / "second"
    blocker.parent.mkdir(parents=True)
    blocker.write_text("a file where the run's folder goes\n")
    p = morphsim(tmp_path, "check-scenes", "first.yaml", "second.yaml", "--edge", "0.1")
    assert p.returncode == 1, p.stdout + p.stderr
    assert "Traceback" not in p.stderr + p.stdout
    rep = tmp_path / "out" / "coarse-0.1"
    rows = {r["scene"]: r for r in json.loads((rep / "validation.json").read_text())}
    assert rows["first"]["converged"] is True and rows["first"]["strain_outside"]["p95"] < 0.01
    assert rows["second"]["failed"] is True and "Error" in rows["second"]["error"]
    md = (rep / "validation.md").read_text()
    assert "| first | yes |" in md and "| second | FAILED |" in md


def test_design_writes_design_json_and_picture(tmp_path):
    ok(morphsim(tmp_path, "design", "design/sphere", "--edge", "0.08"))
    out = tmp_path / "out" / "design_sphere"
    for f in ("design_sphere.yaml", "final.vtu", "summary.json", "design.json", "design.png"):
        assert (out / f).stat().st_size > 0, f
    d = json.loads((out / "design.json").read_text())
    assert d["kind"] == "surface" and d["converged"] is True
    assert d["surfaces"][0]["all"]["surface_max"] < 0.05
    assert not any(k.startswith("_") for k in d["surfaces"][0])            # the pictures' objects left out


def test_sweep_and_its_report(tmp_path):
    _cone_copy(tmp_path / "base.yaml", "cone")
    (tmp_path / "tiny.yaml").write_text(
        "name: tiny\nbase: base.yaml\nset: {output.record: false}\nvary: {mesh.edge: [0.12, 0.1]}\n"
        "collect: [converged, strain_p95, cone_angle_deg]\n")
    ok(morphsim(tmp_path, "sweep", "tiny.yaml", "--workers", "2"))
    out = tmp_path / "out" / "sweeps" / "tiny"
    with open(out / "results.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert [r["status"] for r in rows] == ["ok", "ok"] and [float(r["mesh.edge"]) for r in rows] == [0.12, 0.1]
    assert (out / "results.parquet").stat().st_size > 0
    p = ok(morphsim(tmp_path, "sweep", "report", out))
    assert (out / "report.md").is_file() and "cone_angle_deg" in (out / "report.md").read_text()
    pictures = list((out / "report").glob("*.png"))
    assert pictures and all(f.stat().st_size > 0 for f in pictures)
    assert p.stdout.strip()


# ----------------------------------------------------------------------------------------------
# bad input: one line, exit status 2, from every subcommand that takes a scene
# ----------------------------------------------------------------------------------------------
@pytest.mark.parametrize("command", ["scene", "validate", "check-scenes", "design"])
def test_a_bad_scene_is_one_error_line(tmp_path, bad_scene, command):
    one_error(morphsim(tmp_path, command, bad_scene), BAD_MESSAGE)
    assert not (tmp_path / "out").exists() or command == "design"


def test_a_sweep_with_a_bad_base_scene_is_one_error_line(tmp_path, bad_scene):
    (tmp_path / "sweep.yaml").write_text("name: s\nbase: bad.yaml\nvary: {mesh.edge: [0.1, 0.2]}\n"
                                         "collect: [converged]\n")
    one_error(morphsim(tmp_path, "sweep", "sweep.yaml"), "base: not a valid scene: " + BAD_MESSAGE)
    assert not (tmp_path / "out").exists()


def test_check_scenes_checks_every_scene_before_running_any(tmp_path, bad_scene):
    _cone_copy(tmp_path / "good.yaml", "good")
    one_error(morphsim(tmp_path, "check-scenes", "good.yaml", bad_scene, "--edge", "0.1"), BAD_MESSAGE)
    assert not (tmp_path / "out").exists()


def test_bad_options_are_one_error_line(tmp_path):
    one_error(morphsim(tmp_path, "scene", "cone", "--steps", "0"), "--steps = 0: must be >= 1")
    one_error(morphsim(tmp_path, "check-scenes", "cone", "--edge", "-1"), "--edge = -1.0: allowed: a length > 0")
    one_error(morphsim(tmp_path, "sweep", "sweeps/crease_vs_angle", "--workers", "0"), "--workers = 0: must be >= 1")
    one_error(morphsim(tmp_path, "sweep", "report", tmp_path / "nothing"),
              f"report DIR = {str(tmp_path / 'nothing')!r}: no sweep.json there; allowed: the --out folder of a sweep")


def test_the_summary_line_names_every_coarse_level(capsys):
    """The printed phases name the coarsest level, each finer coarse level and the scene's mesh, with their
    Newton iterations (a level's iterations are not folded into another's)."""
    from types import SimpleNamespace

    from morphsim.cli import _print_summary

    strain = {"outside": {"rms": 1e-3, "p95": 2e-3, "max": 3e-3}, "all": {"rms": 1e-3, "max": 4e-3}}
    s = {"scene": "s", "converged": True, "reason": "converged", "steps": 3125, "wall_s": 70.0, "backend": "warp",
         "device": "cpu", "precision": "f64", "vertices": 10, "triangles": 20, "residual": 1e-10,
         "stretch_energy": 1.0, "bend_energy": 2.0, "strain": strain, "message": "",
         "phases": {"dynamic": {"steps": 3125, "wall_s": 2.0}, "coarse_newton": {"iterations": 101, "wall_s": 2.3},
                    "newton": {"iterations": 34, "wall_s": 37.5, "factorisations": 49},
                    "coarse": {"edge": 0.0526, "triangles": 1953,
                               "finer_levels": [{"edge": 0.02, "triangles": 13782, "newton_iterations": 77,
                                                 "wall_s": 17.3}]}}}
    _print_summary(s, "out", SimpleNamespace(output={"record": False, "vtu": True}), True)
    line = next(ln for ln in capsys.readouterr().out.splitlines() if "phases:" in ln)
    assert "Newton 101 iterations" in line and "on edge 0.02 (13782 triangles) Newton 77 iterations (17.3 s)" in line
    assert line.index("edge 0.02") < line.index("on the scene's mesh Newton 34 iterations")
