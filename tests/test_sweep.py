"""morphsim sweep (issue 12): a real Dask scheduler and two real worker processes on 127.0.0.1, started here
and stopped at the end; coarse cone runs (scenes/cone.yaml at mesh.edge 0.1: about 780 triangles, ~1.3 s a
run in its own process on this machine's 2 cores).

The cone's exact half-angle is arcsin(lambda_par / lambda_perp) = arcsin(lambda_par ** 1.5); the fit at edge
0.1 is within 0.04 deg of it (measured: 58.607 against 58.629 at lambda_par 0.9, 51.557 against 51.597 at
0.85), so 0.2 deg (5x) checks that each row's figures come from its own parameters."""
from __future__ import annotations

import json
import math
import os
import signal
import socket
import subprocess
import sys
import threading
import time

import pytest
import yaml

from morphsim.sweep.engine import ROW_TAIL, _DaskPool, _ThreadPool, run_sweep
from morphsim.sweep.table import read_table
from morphsim.sweep.report import report
from morphsim.base.errors import SweepError
from morphsim.sweep.spec import parse_sweep, run_name

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CONE = os.path.join(ROOT, "scenes", "cone.yaml")
COARSE = {"mesh.edge": 0.1, "output.vtu": False}
CONE_TOL_DEG = 0.2


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Cluster:
    """A ``dask scheduler`` and ``dask worker`` processes (no nanny: one process each, one thread)."""

    def __init__(self, tmp):
        self.tmp, self.procs, self.workers = tmp, [], []
        port = _free_port()
        self.address = f"tcp://127.0.0.1:{port}"
        self._start([sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1", "--port",
                     str(port), "--no-dashboard"], "scheduler")
        for _ in range(2):
            self.add_worker()
        self.wait(2)

    def _start(self, cmd, name):
        log = open(os.path.join(self.tmp, f"{name}-{len(self.procs)}.log"), "w")
        p = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, cwd=ROOT)
        self.procs.append((p, log))
        return p

    def add_worker(self):
        p = self._start([sys.executable, "-m", "distributed.cli.dask_worker", self.address, "--nthreads", "1",
                         "--no-nanny", "--no-dashboard", "--host", "127.0.0.1"], "worker")
        self.workers.append(p)
        return p

    def client(self):
        from distributed import Client

        return Client(self.address, timeout="30s")

    def wait(self, n):
        with self.client() as c:
            c.wait_for_workers(n, timeout=60)

    def pool(self):
        return _DaskPool(0, self.address, lambda m: None)

    def stop(self):
        for p, log in reversed(self.procs):
            if p.poll() is None:
                p.terminate()
        for p, log in self.procs:
            try:
                p.wait(timeout=15)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
            log.close()


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    c = Cluster(str(tmp_path_factory.mktemp("dask")))
    yield c
    c.stop()


def _spec(tmp, vary, collect=("strain_p95", "steps", "converged", "cone_angle_deg", "cone_angle_exact_deg"),
          name="s", **extra):
    raw = {"name": name, "base": CONE, "set": dict(COARSE), "vary": vary, "collect": list(collect), **extra}
    path = os.path.join(tmp, f"{name}.yaml")
    with open(path, "w") as fh:
        yaml.safe_dump(raw, fh)
    return path


def _cli(*args, **kw):
    return subprocess.run([sys.executable, "-m", "morphsim", "sweep", *args], cwd=ROOT, capture_output=True,
                          text=True, **kw)


def _exact_deg(lam):
    return math.degrees(math.asin(lam ** 1.5))


# ----------------------------------------------------------------------------------------------
# on the cluster
# ----------------------------------------------------------------------------------------------
def test_grid_2x3_on_cluster(cluster, tmp_path):
    """The command on a real scheduler: 6 rows with their parameters and their own figures, folders named by
    the parameters, the same table in CSV and Parquet, runs on both workers."""
    lams, hs = [0.85, 0.9], [0.01, 0.015, 0.02]
    path = _spec(str(tmp_path), {"material.lambda_par": lams, "material.thickness": hs},
                 collect=["strain_p95", "steps", "converged", "cone_angle_deg", "cone_angle_exact_deg",
                          "summary.triangles"])
    out = str(tmp_path / "out")
    p = _cli(path, "--out", out, "--scheduler", cluster.address)
    assert p.returncode == 0, p.stderr
    rows = read_table(out)
    assert len(rows) == 6
    assert [(r["material.lambda_par"], r["material.thickness"]) for r in rows] == [(l, h) for l in lams for h in hs]
    for r in rows:
        assert r["status"] == "ok" and r["exit_code"] == 0 and r["error"] == "" and r["converged"] is True
        assert r["cone_angle_exact_deg"] == pytest.approx(_exact_deg(r["material.lambda_par"]), abs=1e-9)
        assert abs(r["cone_angle_deg"] - r["cone_angle_exact_deg"]) < CONE_TOL_DEG
        assert 0 < r["strain_p95"] < 3e-3 and r["steps"] > 0 and r["summary.triangles"] > 500
        assert os.path.basename(r["out_dir"]) == r["name"] == (
            f"material.lambda_par={r['material.lambda_par']!r}__material.thickness={r['material.thickness']!r}")
        with open(os.path.join(r["out_dir"], "summary.json")) as fh:
            s = json.load(fh)
        assert s["thickness"] == r["material.thickness"] and s["steps"] == r["steps"]
    assert len({r["worker"] for r in rows}) == 2
    with open(os.path.join(out, "results.csv")) as fh:
        lines = fh.read().splitlines()
    assert len(lines) == 7 and lines[0].split(",")[-len(ROW_TAIL):] == list(ROW_TAIL)


def test_bad_value_is_a_failed_row_and_report(cluster, tmp_path):
    """A value the scene rejects is a failed row with the scene's message; a run stopped by its step limit
    is not_converged with the solver's reason; the rest run.  The report draws each figure against each
    parameter and lists the failures."""
    path = _spec(str(tmp_path), {"solver.max_steps": [50, 200000], "material.thickness": [0.01, -0.01]},
                 collect=["strain_p95", "steps", "cone_angle_deg", "cone_angle_exact_deg"])
    spec = parse_sweep(yaml.safe_load(open(path)), path)
    out = str(tmp_path / "out")
    pool = cluster.pool()
    try:
        res = run_sweep(spec, out, pool=pool)
    finally:
        pool.close()
    by = {(r["solver.max_steps"], r["material.thickness"]): r for r in res.rows}
    assert len(by) == 4 and res.computed == 2
    for steps in (50, 200000):
        bad = by[(steps, -0.01)]
        assert bad["status"] == "failed" and bad["exit_code"] == 2
        assert bad["error"] == "material.thickness = -0.01: must be > 0"
    assert by[(200000, 0.01)]["status"] == "ok"
    nc = by[(50, 0.01)]
    assert nc["status"] == "not_converged" and nc["exit_code"] == 1 and "max_steps" in nc["error"]
    md = report(out)
    text = open(md).read()
    assert "material.thickness = -0.01: must be > 0" in text and "2 failed" in text
    for fig in ("strain_p95", "steps", "cone_angle_deg"):
        for key in ("solver.max_steps", "material.thickness"):
            assert os.path.isfile(os.path.join(out, "report", f"{fig}__vs__{key}.png"))
    assert not os.path.exists(os.path.join(out, "report", "cone_angle_exact_deg__vs__material.thickness.png"))


def test_worker_killed_mid_run(cluster, tmp_path):
    """SIGKILL one worker while it runs a sweep point, after it finished another: every row still finishes
    (the lost run retried on the other worker), and the finished one is neither lost nor run again."""
    hs = [0.01, 0.012, 0.014, 0.016, 0.018, 0.02]
    path = _spec(str(tmp_path), {"material.thickness": hs}, collect=["steps", "cone_angle_deg"])
    spec = parse_sweep(yaml.safe_load(open(path)), path)
    out = str(tmp_path / "out")
    got, pool = {}, cluster.pool()
    th = threading.Thread(target=lambda: got.update(res=run_sweep(spec, out, pool=pool)), daemon=True)
    th.start()
    runs = os.path.join(out, "runs")
    victim = finished_before = None
    t0 = time.time()
    while victim is None and time.time() - t0 < 60:
        time.sleep(0.05)
        if not os.path.isdir(runs):
            continue
        done, running = {}, {}
        for d in os.listdir(runs):
            att, res = os.path.join(runs, d, "attempt.json"), os.path.join(runs, d, "result.json")
            try:
                a = json.load(open(att))
            except (OSError, ValueError):
                continue
            (done if os.path.isfile(res) else running)[d] = a["pid"]
        for d, pid in running.items():
            mine = [x for x, q in done.items() if q == pid]
            if mine:
                victim, finished_before = (d, pid), mine[0]
                break
    assert victim is not None, "no worker was seen running a second point"
    mtime = os.path.getmtime(os.path.join(runs, finished_before, "result.json"))
    os.kill(victim[1], signal.SIGKILL)
    th.join(timeout=120)
    pool.close()
    assert not th.is_alive()
    res = got["res"]
    assert len(res.rows) == 6 and all(r["status"] == "ok" for r in res.rows)
    lost = next(r for r in res.rows if r["name"] == victim[0])
    assert lost["attempts"] == 2 and lost["worker"] != f"{socket.gethostname()}:{victim[1]}"
    kept = next(r for r in res.rows if r["name"] == finished_before)
    assert kept["attempts"] == 1 and os.path.getmtime(os.path.join(runs, finished_before, "result.json")) == mtime
    cluster.workers = [w for w in cluster.workers if w.pid != victim[1]]
    cluster.add_worker()                      # two workers again for the tests after this one
    cluster.wait(2)


def test_resume_after_interrupt(cluster, tmp_path):
    """Ctrl-C (SIGINT) mid-sweep writes the rows done so far and exits 130; --resume then runs exactly the
    runs that are not complete and leaves the complete ones untouched."""
    hs = [0.01, 0.012, 0.014, 0.016, 0.018, 0.02]
    path = _spec(str(tmp_path), {"material.thickness": hs}, collect=["steps", "cone_angle_deg"])
    out = str(tmp_path / "out")
    runs = os.path.join(out, "runs")
    p = subprocess.Popen([sys.executable, "-m", "morphsim", "sweep", path, "--out", out, "--scheduler",
                          cluster.address], cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        t0 = time.time()
        while time.time() - t0 < 60:
            n = sum(os.path.isfile(os.path.join(runs, d, "result.json")) for d in os.listdir(runs)) \
                if os.path.isdir(runs) else 0
            if n >= 2:
                break
            time.sleep(0.05)
        p.send_signal(signal.SIGINT)
        _, err = p.communicate(timeout=60)
    finally:
        if p.poll() is None:
            p.kill()
            p.wait()
    assert p.returncode == 130, err
    complete = {d: os.path.getmtime(os.path.join(runs, d, "result.json")) for d in os.listdir(runs)
                if os.path.isfile(os.path.join(runs, d, "result.json"))}
    assert 2 <= len(complete) < 6
    assert {r["name"] for r in read_table(out)} == set(complete)
    q = _cli(path, "--out", out, "--scheduler", cluster.address, "--resume", timeout=120)
    assert q.returncode == 0, q.stderr
    assert f"{len(complete)} complete already; running {6 - len(complete)}" in q.stderr
    rows = read_table(out)
    assert [r["material.thickness"] for r in rows] == hs and all(r["status"] == "ok" for r in rows)
    for d, m in complete.items():
        assert os.path.getmtime(os.path.join(runs, d, "result.json")) == m


# ----------------------------------------------------------------------------------------------
# bad sweep files, names, the pool without Dask
# ----------------------------------------------------------------------------------------------
def test_bad_sweep_file_exits_2_naming_the_key(tmp_path):
    path = _spec(str(tmp_path), {"material.lambda_pr": [0.8, 0.9]})
    p = _cli(path, "--out", str(tmp_path / "out"))
    assert p.returncode == 2
    assert "morphsim: error: vary.material.lambda_pr: unknown scene key; allowed keys: lambda_par" in p.stderr
    assert not os.path.exists(tmp_path / "out" / "runs")


@pytest.mark.parametrize("vary, extra, message", [
    ({"zip": [{"material.lambda_par": [0.8, 0.9], "material.thickness": [0.01]}]}, {},
     "vary.zip[0] = "),
    ({"mesh.edge": {"logspace": [-3, -2, 3]}}, {}, "vary.mesh.edge.logspace = [-3, -2, 3]: start and stop"),
    ({"mesh.edge": 0.1}, {}, "vary.mesh.edge = 0.1: expected a non-empty list"),
    ({"patterns.A.alpha": [1.0]}, {}, "vary.patterns.A.alpha: not used by kind 'circle'"),
    ({"interfaces.0.through": [[0.0, 0.0]]}, {}, "vary.interfaces.0.through: the scene has no interfaces"),
    ({"material.thickness": [0.01]}, {"collect": ["cone_angel"]}, "collect[0] = 'cone_angel': unknown figure"),
    ({"material.thickness": [0.01]}, {"set": {"solver.damp": "fire"}}, "set.solver.damp: unknown scene key"),
    ({"material.thickness": [0.01]}, {"bogus": 1}, "bogus: unknown key"),
])
def test_sweep_file_errors(vary, extra, message):
    raw = {"base": CONE, "vary": vary, **extra}
    with pytest.raises(SweepError) as e:
        parse_sweep(raw, os.path.join(ROOT, "x.yaml"))
    assert str(e.value).startswith(message), str(e.value)


def test_grid_spaces_zip_and_names():
    raw = {"base": CONE, "vary": {"material.thickness": {"linspace": [0.01, 0.02, 3]},
                                  "zip": [{"material.lambda_par": [0.8, 0.9], "mesh.edge": {"logspace": [0.05, 0.2, 2]}}]}}
    spec = parse_sweep(raw, os.path.join(ROOT, "x.yaml"))
    assert spec.keys == ["material.thickness", "material.lambda_par", "mesh.edge"]
    got = [tuple(p.params.values()) for p in spec.points]
    assert got == [(h, l, e) for h in (0.01, 0.015, 0.02) for l, e in ((0.8, 0.05), (0.9, 0.2))]
    assert len({p.name for p in spec.points}) == 6
    long = run_name({f"patterns.P{i}.alpha": 1.0 + i / 3 for i in range(10)})
    assert len(long) <= 120 and "__h" in long
    assert run_name({"a": "x/y"}) == "a=x_y"


def test_thread_pool_without_dask(tmp_path, monkeypatch):
    """The fallback pool (no Dask), with each run a fresh interpreter (the Dask tests fork them from the
    template): the same rows."""
    monkeypatch.setenv("MORPHSIM_SWEEP_LAUNCH", "subprocess")
    path = _spec(str(tmp_path), {"material.thickness": [0.01, -0.01]}, collect=["cone_angle_deg"])
    spec = parse_sweep(yaml.safe_load(open(path)), path)
    res = run_sweep(spec, str(tmp_path / "out"), pool=_ThreadPool(2, lambda m: None))
    assert [r["status"] for r in res.rows] == ["ok", "failed"]
    assert abs(res.rows[0]["cone_angle_deg"] - _exact_deg(0.9)) < CONE_TOL_DEG


def test_cli_help_does_not_import_dask():
    code = ("import sys; from morphsim.cli import build_parser; build_parser(); "
            "print(any(m.split('.')[0] in ('dask', 'distributed') for m in sys.modules))")
    p = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True)
    assert p.stdout.strip() == "False", p.stderr


def test_tools_sweeps_are_valid_sweeps():
    """The tools' sweeps (tools/error_vs_runtime.py, tools/stability.py) build sweeps whose every scene parses:
    the quick cone plan as one zip group of the scene file and its settings, in the plan's order."""
    sys.path.insert(0, os.path.join(ROOT, "tools"))
    try:
        import error_vs_runtime as evr
    finally:
        sys.path.pop(0)
    from morphsim.sweep.spec import point_scene

    runs = evr.plan(True, ["cone", "circles_elliptic"], [0.08])
    spec = evr.sweep_spec(runs, 150000, 600)
    assert spec.n_runs == len(runs) and spec.runner.endswith("error_vs_runtime.py:sweep_run")
    for (label, cfg), p in zip(runs, spec.points):
        s = point_scene(spec, p)
        assert (s.edge, s.material.thickness, s.solver["damping"], s.solver["threads"]) == (
            cfg["edge"], cfg["thickness"], cfg["damping"], cfg["threads"])
        assert s.patterns["A"].buckle == ("down" if cfg["scene"] == "circles_elliptic" else "up")
