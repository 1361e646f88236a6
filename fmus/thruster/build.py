"""Build the C plant FMU ``AstroBabyThruster`` (FMI 2.0 and 3.0 co-simulation).

    python fmus/thruster/build.py [-o fmus/build] [--fmi 2 3] [--variant no_reset]

writes ``fmus/build/AstroBabyThruster-fmi2.fmu`` and ``AstroBabyThruster-fmi3.fmu``.
From Python::

    build(2, out_dir)                        # -> out_dir/AstroBabyThruster-fmi2.fmu
    build(3, out_dir, variant="no_reset")    # -> out_dir/AstroBabyThruster_no_reset-fmi3.fmu

The model is ``thruster.c`` (see its header for the equations).  The FMI API
layer is the one the project's test FMUs use (``tests/fmus/src``: ``fmi2.c``,
``fmi3.c``, ``common.c``, ``model.h``), and so are the model-description
writers of ``tests/fmus/build.py``; the FMI headers are the ones fmpy ships
(``fmpy/c-code``), the compiler is the system ``gcc``.  One specification,
:data:`VARIABLES`, gives both ``modelDescription.xml`` and the C variable
table (``thruster_vars.h``, generated), so value references cannot drift.

FMI 2.0 has no arrays: a vector variable ``position`` of length 3 becomes the
scalars ``position[0]``, ``position[1]``, ``position[2]`` (0-based, as our
scenarios index vectors); FMI 3.0 declares it as one ``Float64`` array of
dimension 3.
"""

from __future__ import annotations

import argparse
import importlib.util
import shutil
import subprocess
import sys
import tempfile
import uuid
import zipfile
from dataclasses import dataclass
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
KIT = ROOT / "tests" / "fmus"  # the test FMUs' builder and FMI layer
MODEL_NAME = "AstroBabyThruster"
GENERATION_TOOL = "astrobaby fmus/thruster/build.py"
VARIANTS = ("no_reset",)  # fmi2Reset / fmi3Reset return an error


def _kit():
    """``tests/fmus/build.py`` as a module (its XML writers and platform names)."""
    name = "astrobaby_testfmu_build"
    if name not in sys.modules:
        spec = importlib.util.spec_from_file_location(name, KIT / "build.py")
        module = importlib.util.module_from_spec(spec)
        sys.modules[name] = module  # dataclasses look their module up
        spec.loader.exec_module(module)
    return sys.modules[name]


@dataclass(frozen=True)
class Spec:
    """One variable of the plant: ``size`` 0 for a scalar, n for a vector."""

    name: str
    size: int
    causality: str  # input, parameter, output
    variability: str  # continuous, fixed, tunable
    start: tuple[float, ...] | None
    description: str
    type: str = "Float64"


ZERO3 = (0.0, 0.0, 0.0)

#: every variable, in value-reference order; the C field has the variable's name
VARIABLES = (
    Spec(
        "thrust",
        4,
        "input",
        "continuous",
        (0.0,) * 4,
        "commands [main, roll, pitch, yaw]: main in [0, 1] along the nose (+x), couples in [-1, 1] "
        "about body x, y, z; clipped",
    ),
    Spec("mass", 0, "parameter", "fixed", (10.0,), "mass, kg"),
    Spec("inertia", 3, "parameter", "fixed", (1.0, 2.0, 2.5), "principal moments of inertia, kg m2"),
    Spec("max_force", 0, "parameter", "fixed", (2.0,), "thrust of the main engine at command 1, N"),
    Spec("max_torque", 0, "parameter", "fixed", (0.2,), "torque of each couple at command 1, N m"),
    Spec("substeps", 0, "parameter", "fixed", (10,), "RK4 steps per communication step", "Int32"),
    Spec("start_position", 3, "parameter", "tunable", ZERO3, "position at initialization (reset), m, world"),
    Spec(
        "start_rotation", 3, "parameter", "tunable", ZERO3, "rotation vector body->world at initialization (reset), rad"
    ),
    Spec("start_velocity", 3, "parameter", "tunable", ZERO3, "velocity at initialization (reset), m/s, world"),
    Spec(
        "start_angular_velocity",
        3,
        "parameter",
        "tunable",
        ZERO3,
        "angular velocity at initialization (reset), rad/s, body",
    ),
    Spec("beacon_position", 3, "parameter", "tunable", (10.0, 0.0, 0.0), "beacon at initialization (reset), m, world"),
    Spec("sensors", 3, "output", "continuous", None, "distance (m), yaw, pitch (rad) of the beacon, body axes"),
    Spec("distance", 0, "output", "continuous", None, "distance to the beacon, m"),
    Spec("angles", 3, "output", "continuous", None, "yaw, pitch, off_axis of the beacon direction, rad"),
    Spec("position", 3, "output", "continuous", None, "position, m, world"),
    Spec("velocity", 3, "output", "continuous", None, "velocity, m/s, world"),
    Spec("rotation", 3, "output", "continuous", None, "rotation vector body->world (norm <= pi), rad"),
    Spec("angular_velocity", 3, "output", "continuous", None, "angular velocity, rad/s, body"),
    Spec("t_optimal", 0, "output", "continuous", None, "time-optimal bound (turn, then thrust) from the start pose, s"),
)

_WRITABLE = {"input": "W_INPUT", "output": "W_NONE", "fixed": "W_PARAM_FIXED", "tunable": "W_PARAM_TUNABLE"}
_CTYPE = {"Float64": "T_F64", "Int32": "T_I32"}


def _fmt(x: float) -> str:
    return repr(int(x)) if isinstance(x, int) else repr(float(x))


def _variables(fmi: int) -> list[tuple[object, str]]:
    """(kit ``Var``, C field) per FMI variable; FMI 2 vectors become ``name[k]`` scalars."""
    kit = _kit()
    out: list[tuple[object, str]] = [(kit.TIME, "base.time")]
    for s in VARIABLES:
        output = s.causality == "output"
        common = dict(
            type=s.type,
            causality=s.causality,
            variability="continuous" if output or s.causality == "input" else s.variability,
            description=s.description,
            deps=[] if output else None,
        )
        if s.size == 0 or fmi == 3:
            start = None if s.start is None else " ".join(_fmt(x) for x in s.start)
            dims = [s.size] if s.size else []
            out.append((kit.Var(s.name, len(out), start=start, dims=dims, **common), s.name))
            continue
        for k in range(s.size):
            start = None if s.start is None else _fmt(s.start[k])
            out.append((kit.Var(f"{s.name}[{k}]", len(out), start=start, **common), f"{s.name}[{k}]"))
    return out


def _writable(var) -> str:
    if var.causality == "independent":
        return "W_NONE"
    return _WRITABLE[var.variability if var.causality == "parameter" else var.causality]


def c_table(fmi: int) -> str:
    """The C variable table ``MODEL_VARS`` for this FMI version."""
    rows = []
    for var, field in _variables(fmi):
        t = _CTYPE[var.type]
        if var.dims:
            rows.append(f"    ARR({var.vr}, {t}, {field}, {var.dims[0]}, {_writable(var)}),")
        else:
            rows.append(f"    VAR({var.vr}, {t}, {field}, {_writable(var)}),")
    return (
        "/* generated by fmus/thruster/build.py -- do not edit */\n"
        "const VarDef MODEL_VARS[] = {\n" + "\n".join(rows) + "\n};\n"
    )


def model_description(fmi: int, guid: str) -> str:
    """modelDescription.xml of this FMI version."""
    kit = _kit()
    m = kit.Model(
        MODEL_NAME,
        "The Astro-baby thruster robot: rigid body in zero gravity, quaternion attitude, "
        "RK4, sub thruster layout, beacon sensors (noise-free)",
        [v for v, _ in _variables(fmi)],
        stop_time=20.0,
        step_size=0.01,
    )
    writer = kit._fmi2_xml if fmi == 2 else kit._fmi3_xml
    return writer(m, guid, MODEL_NAME, tool=GENERATION_TOOL)


def guid(fmi: int) -> str:
    return f"{{{uuid.uuid5(uuid.NAMESPACE_URL, f'https://astrobaby/fmus/thruster/fmi{fmi}')}}}"


def fmu_filename(fmi: int, variant: str | None = None) -> str:
    return f"{MODEL_NAME}{'_' + variant if variant else ''}-fmi{fmi}.fmu"


def build(fmi: int, out_dir: Path | str, *, variant: str | None = None) -> Path:
    """Build one FMU into ``out_dir`` and return its path (no cache: about 1 s)."""
    if fmi not in (2, 3):
        raise ValueError(f"fmi must be 2 or 3, not {fmi!r}")
    if variant is not None and variant not in VARIANTS:
        raise ValueError(f"unknown variant {variant!r}, expected one of {VARIANTS}")
    kit = _kit()
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    target = out_dir / fmu_filename(fmi, variant)
    g = guid(fmi)
    with tempfile.TemporaryDirectory(prefix="fmu-thruster-") as tmp:
        tmp = Path(tmp)
        (tmp / "thruster_vars.h").write_text(c_table(fmi))
        root = tmp / "fmu"
        lib = root / "binaries" / kit.binary_platform(fmi) / f"{MODEL_NAME}.so"
        lib.parent.mkdir(parents=True)
        (root / "modelDescription.xml").write_text(model_description(fmi, g), encoding="utf-8")
        defines = ["-DFAIL_RESET"] if variant == "no_reset" else []
        cmd = [
            "gcc",
            "-shared",
            "-fPIC",
            "-O2",
            "-std=gnu11",
            "-Wall",
            "-fvisibility=hidden",
            f"-DFMI_VERSION={fmi}",
            f'-DMODEL_GUID="{g}"',
            *defines,
            f"-I{kit.FMI_HEADERS}",
            f"-I{kit.SRC_DIR}",
            f"-I{tmp}",
            str(HERE / "thruster.c"),
            str(kit.SRC_DIR / f"fmi{fmi}.c"),
            "-o",
            str(lib),
            "-lm",
        ]
        res = subprocess.run(cmd, capture_output=True, text=True)
        if res.returncode != 0:
            raise RuntimeError(f"gcc failed for {MODEL_NAME} (FMI {fmi}):\n{' '.join(cmd)}\n{res.stderr}")
        tmp_zip = tmp / target.name
        with zipfile.ZipFile(tmp_zip, "w", zipfile.ZIP_DEFLATED) as zf:
            for p in sorted(root.rglob("*")):
                zf.write(p, p.relative_to(root).as_posix())
        shutil.move(str(tmp_zip), target)
    return target


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python fmus/thruster/build.py", description=__doc__.strip().splitlines()[0])
    ap.add_argument("-o", "--out", default=str(ROOT / "fmus" / "build"), help="output folder (default fmus/build)")
    ap.add_argument("--fmi", type=int, nargs="+", choices=(2, 3), default=[2, 3], help="FMI versions (default 2 3)")
    ap.add_argument("--variant", choices=VARIANTS, help="a broken variant, for tests")
    args = ap.parse_args(argv)
    for fmi in args.fmi:
        print(build(fmi, args.out, variant=args.variant))
    return 0


if __name__ == "__main__":
    sys.exit(main())
