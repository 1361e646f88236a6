"""The installed package: one import name, ``astrobaby``; the command line starts without the heavy rooms;
no two modules import each other; no module over 500 lines."""

from __future__ import annotations

import ast
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
ROOMS = ("cosim", "plant", "controller", "analysis", "sweep", "gym")


def modules() -> dict[str, Path]:
    """``astrobaby.<room>.<module>`` -> its file, for every module of the package."""
    out = {"astrobaby" if f.stem == "__init__" else f"astrobaby.{f.stem}": f for f in (ROOT / "astrobaby").glob("*.py")}
    for room in ROOMS:
        for f in sorted((ROOT / room).rglob("*.py")):
            parts = list(f.relative_to(ROOT).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts.pop()
            out[".".join(["astrobaby", *parts])] = f
    return out


def imported(name: str, path: Path, known: dict[str, Path]) -> set[str]:
    """The package's modules that module ``name`` imports anywhere in its text (also inside functions)."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parts = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join(parts + ([base] if base else []))
            targets = [base] + [f"{base}.{a.name}" for a in node.names]
        else:
            continue
        found.update(t for t in targets if t in known and t != name)
    return found


def test_no_two_modules_import_each_other():
    known = modules()
    graph = {name: imported(name, path, known) for name, path in known.items()}
    pairs = sorted({tuple(sorted((a, b))) for a, deps in graph.items() for b in deps if a in graph.get(b, ())})
    assert pairs == [], f"modules that import each other: {pairs}"


def test_no_module_over_500_lines():
    long = {
        name: n for name, path in modules().items() if (n := len(path.read_text(encoding="utf-8").splitlines())) > 500
    }
    assert long == {}, f"modules over 500 lines: {long}"


def test_the_learner_is_an_adapter_over_its_parts():
    """``controller/learner.py`` (the Slave adapter) is at most 200 lines, every other module of the
    learner at most 400: each mechanism is a module of its own."""
    lengths = {p.name: len(p.read_text(encoding="utf-8").splitlines()) for p in (ROOT / "controller").glob("*.py")}
    assert lengths["learner.py"] <= 200, lengths["learner.py"]
    assert {n: k for n, k in lengths.items() if k > 400} == {}


def python(code: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", code], cwd=cwd, capture_output=True, text=True, timeout=120)


def test_only_astrobaby_is_importable_outside_the_checkout(tmp_path):
    ok = python("import astrobaby, astrobaby.plant, astrobaby.cosim.fmu; print(astrobaby.__version__)", tmp_path)
    assert ok.returncode == 0, ok.stderr
    assert ok.stdout.strip() and ok.stdout.strip() != "0+unknown"
    for room in ROOMS:
        proc = python(f"import {room}", tmp_path)
        assert proc.returncode != 0 and "ModuleNotFoundError" in proc.stderr, (room, proc.stdout, proc.stderr)


def test_python_m_astrobaby_is_the_command_line(tmp_path):
    proc = subprocess.run(
        [sys.executable, "-m", "astrobaby", "--help"], cwd=tmp_path, capture_output=True, text=True, timeout=120
    )
    assert proc.returncode == 0, proc.stderr
    for command in ("run", "validate", "simulate", "compare", "kb", "export", "analyze", "report", "sweep"):
        assert command in proc.stdout


def test_the_command_line_imports_a_command_s_module_only_when_it_runs(tmp_path):
    """``validate`` loads none of python-control, SciPy, Matplotlib, pythonfmu, Exudyn and numba (the plant
    and the learner are checked, not built); ``--help`` and a command's ``--help`` not even NumPy."""
    probe = (
        "import sys\nfrom astrobaby.cosim.cli import main\n"
        "try:\n    main(sys.argv[1:])\nexcept SystemExit:\n    pass\n"
        "heavy = ('control', 'scipy', 'matplotlib', 'pythonfmu', 'exudyn', 'numba', 'numpy')\n"
        "print(' '.join(sorted(m for m in heavy if m in sys.modules)))\n"
    )

    def run(*argv):
        return subprocess.run(
            [sys.executable, "-c", probe, *argv], cwd=tmp_path, capture_output=True, text=True, timeout=120
        )

    helped = run("--help")
    assert helped.returncode == 0, helped.stderr
    assert helped.stdout.splitlines()[-1] == ""
    for argv in (["kb", "show", "--help"], ["export", "plant", "--help"], ["analyze", "--help"], ["sweep", "--help"]):
        proc = run(*argv)
        assert proc.stdout.splitlines()[-1] == "", (argv, proc.stdout)
    validated = run("validate", str(ROOT / "scenarios" / "beacon.yaml"))
    assert "ok (2 components" in validated.stdout, validated.stderr
    assert validated.stdout.splitlines()[-1] == "numpy"


def test_the_wheel_holds_one_top_level_package_and_every_module(tmp_path):
    """Built from a copy of the tracked files (setuptools keeps a ``build/`` folder in the source tree,
    whose stale modules would otherwise go into the wheel)."""
    tracked = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True)
    source = tmp_path / "source"
    for name in tracked.stdout.splitlines():
        if (ROOT / name).is_file():
            (source / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(ROOT / name, source / name)
    for name in modules().values():  # and the new modules not yet committed
        (source / name.relative_to(ROOT)).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(name, source / name.relative_to(ROOT))
    out = tmp_path / "wheel"
    proc = subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q", "-w", str(out), str(source)],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert proc.returncode == 0, proc.stderr
    (wheel,) = out.glob("astrobaby-*.whl")
    with zipfile.ZipFile(wheel) as z:
        names = z.namelist()
        (top,) = [n for n in names if n.endswith(".dist-info/top_level.txt")]
        assert z.read(top).decode().split() == ["astrobaby"]
        assert {n.split("/")[0] for n in names if not n.split("/")[0].endswith(".dist-info")} == {"astrobaby"}
    packaged = {n for n in names if n.endswith(".py")}
    expected = {
        "/".join(["astrobaby", *p.relative_to(ROOT).parts[p.relative_to(ROOT).parts[0] == "astrobaby" :]])
        for p in modules().values()
    }
    assert packaged == expected


def test_an_exported_fmu_imports_only_astrobaby_names(tmp_path):
    """The FMU's Python runs in someone else's interpreter: its entry module imports ``astrobaby.*`` alone."""
    fmu = tmp_path / "Plant.fmu"
    proc = subprocess.run(
        [sys.executable, "-m", "astrobaby", "export", "plant", "-o", str(fmu)],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stderr
    with zipfile.ZipFile(fmu) as z:
        ours = [
            n
            for n in z.namelist()
            if n.startswith("resources/") and n.endswith(".py") and not n.startswith("resources/pythonfmu/")
        ]
        assert ours == ["resources/astrobaby_fmu.py"]
        tree = ast.parse(z.read(ours[0]).decode())
    roots = {a.name.split(".")[0] for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
    roots |= {n.module.split(".")[0] for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)}
    assert roots == {"astrobaby"}
