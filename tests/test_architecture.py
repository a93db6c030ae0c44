"""The architecture contract: the layers of ``pyproject.toml`` hold (import-linter, imports inside functions
included), no module imports another module's private name, no function runs over 100 lines outside the
kernel definitions, and every subpackage says in its docstring what it holds and what it may import."""
from __future__ import annotations

import ast
import os
import pathlib
import shutil
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
PACKAGES = ("morphsim", "kernels")
#: the limit of the style guide; kernel factories (functions defining Warp / Taichi kernels as closures over
#: the precision's types) are exempt: a kernel is one unit however long
MAX_FUNCTION_LINES = 100


def _sources(*roots):
    for root in roots:
        yield from sorted((ROOT / root).rglob("*.py"))


def _module_of(path: pathlib.Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _absolute(node: ast.ImportFrom, module: str, is_package: bool) -> str:
    if not node.level:
        return node.module or ""
    base = module.split(".") if is_package else module.split(".")[:-1]
    base = base[:len(base) - (node.level - 1)]
    return ".".join(base + ([node.module] if node.module else []))


def test_the_layers_contract_holds():
    """``lint-imports`` over morphsim and kernels: the layers, no cycle between siblings at any depth, private
    modules only inside their package (the contracts are in pyproject.toml)."""
    exe = shutil.which("lint-imports") or os.path.join(os.path.dirname(sys.executable), "lint-imports")
    r = subprocess.run([exe, "--no-cache"], cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 0, r.stdout[-4000:] + r.stderr[-2000:]
    assert "3 kept, 0 broken" in r.stdout, r.stdout[-2000:]


def test_the_contract_fails_on_an_upward_import(tmp_path):
    """The contract can fail: a copy of the package where the geometry layer imports the pipeline is refused."""
    for pkg in PACKAGES:
        shutil.copytree(ROOT / pkg, tmp_path / pkg, ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copy(ROOT / "pyproject.toml", tmp_path / "pyproject.toml")
    bad = tmp_path / "morphsim" / "geometry" / "polyline.py"
    bad.write_text(bad.read_text() + "\n\ndef _upward():\n    from morphsim.pipeline.run import run_scene\n")
    exe = shutil.which("lint-imports") or os.path.join(os.path.dirname(sys.executable), "lint-imports")
    env = dict(os.environ, PYTHONPATH=str(tmp_path))
    r = subprocess.run([exe, "--no-cache"], cwd=tmp_path, capture_output=True, text=True, env=env)
    assert r.returncode != 0 and "morphsim.geometry.polyline -> morphsim.pipeline.run" in r.stdout, r.stdout[-3000:]


def _private_imports(paths):
    """``(file, line, text)`` of every import of a private name (``_x``) from another module of ours, and every
    ``module._x`` access through a module alias of ours."""
    found = []
    for path in paths:
        module = _module_of(path) if path.parts[len(ROOT.parts)] in PACKAGES else ""
        tree = ast.parse(path.read_text(encoding="utf-8"))
        aliases = {}
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom):
                src = _absolute(node, module, path.name == "__init__.py")
                if src.split(".")[0] not in PACKAGES or src == module:
                    continue
                for a in node.names:
                    full = f"{src}.{a.name}"
                    if (ROOT / (full.replace(".", "/") + ".py")).exists() or (ROOT / full.replace(".", "/")).is_dir():
                        aliases[a.asname or a.name] = full
                    elif a.name.startswith("_"):
                        found.append((str(path.relative_to(ROOT)), node.lineno, f"from {src} import {a.name}"))
            elif isinstance(node, ast.Import):
                for a in node.names:
                    if a.name.split(".")[0] in PACKAGES and a.asname:
                        aliases[a.asname] = a.name
        for node in ast.walk(tree):
            if (isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) and node.value.id in aliases
                    and node.attr.startswith("_") and not node.attr.startswith("__")):
                found.append((str(path.relative_to(ROOT)), node.lineno, f"{aliases[node.value.id]}.{node.attr}"))
    return found


def test_no_module_imports_another_modules_private_name():
    found = _private_imports(_sources("morphsim", "kernels", "tools"))
    assert not found, "\n".join(f"{f}:{n}: {t}" for f, n, t in found)


def test_the_private_name_check_finds_one(tmp_path):
    """The check can fail: a file that takes a private name from another module is reported."""
    probe = ROOT / "tools" / "_probe_private_import.py"
    try:
        probe.write_text("from morphsim.sim.scales import _vertex_stiffness\n")
        assert _private_imports([probe]) == [("tools/_probe_private_import.py", 1,
                                             "from morphsim.sim.scales import _vertex_stiffness")]
    finally:
        probe.unlink()


def _defines_kernels(fn: ast.AST) -> bool:
    """Whether ``fn`` defines Warp or Taichi kernels / functions (a nested def decorated as one)."""
    for node in ast.walk(fn):
        if node is not fn and isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            for d in node.decorator_list:
                name = ast.unparse(d)
                if any(k in name for k in ("kernel", "func")):
                    return True
    return False


def test_no_function_over_100_lines_outside_kernel_definitions():
    long = []
    for path in _sources(*PACKAGES):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                n = node.end_lineno - node.lineno + 1
                if n > MAX_FUNCTION_LINES and not _defines_kernels(node):
                    long.append(f"{path.relative_to(ROOT)}:{node.lineno} {node.name}: {n} lines")
    assert not long, "\n".join(long)


@pytest.mark.parametrize("package", sorted(p.parent.name for p in (ROOT / "morphsim").glob("*/__init__.py")))
def test_every_layer_says_what_it_holds_and_may_import(package):
    doc = ast.get_docstring(ast.parse((ROOT / "morphsim" / package / "__init__.py").read_text(encoding="utf-8")))
    assert doc and "May import" in doc and len(doc) > 120, f"morphsim/{package}/__init__.py: {doc!r}"


def test_every_public_list_names_what_its_module_defines():
    """``__all__`` of each module lists only names the module itself defines (not names it imports from
    another module: those have one home, and the facades re-export them lazily)."""
    wrong = []
    for path in _sources(*PACKAGES):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        defined = set()
        public = None
        for node in tree.body:
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
                defined.add(node.name)
            elif isinstance(node, (ast.Assign, ast.AnnAssign)):
                targets = node.targets if isinstance(node, ast.Assign) else [node.target]
                names = {t.id for t in targets if isinstance(t, ast.Name)}
                if "__all__" in names and isinstance(node.value, (ast.List, ast.Tuple)):
                    public = [ast.literal_eval(e) for e in node.value.elts]
                defined |= names
        for name in public or ():
            if name not in defined:
                wrong.append(f"{path.relative_to(ROOT)}: {name}")
    assert not wrong, "\n".join(wrong)
