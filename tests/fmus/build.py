"""Build the astrobaby test FMUs (FMI 2.0 and 3.0 co-simulation, plus broken variants).

    python tests/fmus/build.py OUT_DIR        # build every FMU and variant into OUT_DIR

From Python::

    build("ode", 2, out_dir)                          # -> out_dir/ode-fmi2.fmu
    build("ode", 3, out_dir, variant="guid_mismatch") # -> out_dir/ode_guid_mismatch-fmi3.fmu

Each build writes modelDescription.xml, compiles the C sources in ``src/`` with
``gcc -shared -fPIC -O2`` against the FMI headers shipped with fmpy and zips the
result. Nothing is cached; every call builds from scratch in a temporary directory.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import tempfile
import uuid
import zipfile
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from xml.sax.saxutils import quoteattr

import fmpy

SRC_DIR = Path(__file__).resolve().parent / "src"
FMI_HEADERS = Path(fmpy.__file__).resolve().parent / "c-code"
GENERATION_TOOL = "astrobaby tests/fmus/build.py"

MODELS = ("ode", "feedthrough", "discard", "loop_a", "loop_b")

#: working variants whose doStep after ``CRASH_AFTER`` steps ends the process or never returns
CRASHES = ("segfault", "abort", "exit", "hang")

#: broken variants; all of them can be built from any model, but the tests use ``ode``
VARIANTS = (
    "guid_mismatch",
    "fail_instantiate",
    "no_binary",
    "no_model_description",
    "not_a_zip",
    "fmi1",
    "model_exchange_only",  # ode only
    "garbage_binary",
    "wrong_identifier",
    "terminate",
    *CRASHES,
    "me_terminate_step",  # ode only, model exchange
    "me_terminate_event",  # ode only, model exchange
)

#: the model-exchange variants (the 'ode' model only)
ME_VARIANTS = ("model_exchange_only", "me_terminate_step", "me_terminate_event")

#: steps after which the ``terminate`` variant asks to end the simulation
TERMINATE_AFTER = 10
#: completed steps after which the crash variants' next doStep crashes (or hangs)
CRASH_AFTER = 3
#: time (s) at which the ``me_terminate_*`` variants ask to end it (the 10th step's end at 0.1 s)
TERMINATE_AT = 1.0


# --------------------------------------------------------------------------- model specs


@dataclass
class Var:
    name: str
    vr: int
    type: str  # FMI 3 type name: Float64, Float32, Int32, Int64, UInt8, UInt64, Boolean, String
    causality: str
    variability: str
    start: str | None = None
    initial: str | None = None
    description: str | None = None
    derivative: str | None = None  # name of the state this variable is the derivative of
    dims: list[int | str] = field(default_factory=list)  # fixed size or name of a structural parameter
    min: str | None = None
    max: str | None = None
    deps: list[str] | None = None  # ModelStructure dependencies (outputs / derivatives)
    init_deps: list[str] | None = None  # dependencies as InitialUnknown
    fmi: tuple[int, ...] = (2, 3)


@dataclass
class Model:
    name: str
    description: str
    variables: list[Var]
    stop_time: float = 1.0
    step_size: float = 0.1


FMI2_TYPES = {"Float64": "Real", "Int32": "Integer", "Boolean": "Boolean", "String": "String"}

TIME = Var("time", 0, "Float64", "independent", "continuous", description="Simulation time")


def _ode() -> Model:
    return Model(
        "ode",
        "x' = -a*x + b*u, x(0) = x0, y = x (exact solution for held input in doStep)",
        [
            TIME,
            Var("x0", 1, "Float64", "parameter", "fixed", "1", description="Initial value of x"),
            Var("a", 2, "Float64", "parameter", "tunable", "1", description="Decay rate"),
            Var("b", 3, "Float64", "parameter", "tunable", "1", description="Input gain"),
            Var("u", 4, "Float64", "input", "continuous", "0", description="Input"),
            Var("x", 5, "Float64", "output", "continuous", description="State", deps=["x"], init_deps=["x0"]),
            Var(
                "der(x)",
                6,
                "Float64",
                "local",
                "continuous",
                derivative="x",
                description="Derivative of x",
                deps=["x", "u"],
                init_deps=["x0", "a", "b", "u"],
            ),
            Var("y", 7, "Float64", "output", "continuous", description="Output y = x", deps=["x"], init_deps=["x0"]),
        ],
        stop_time=3.0,
        step_size=0.1,
    )


def _discard() -> Model:
    return Model(
        "discard",
        "x' = u with one explicit Euler step per doStep; doStep with h > h_max is discarded",
        [
            TIME,
            Var(
                "h_max",
                1,
                "Float64",
                "parameter",
                "tunable",
                "0.05",
                description="Largest accepted communication step size",
            ),
            Var("x0", 2, "Float64", "parameter", "fixed", "0", description="Initial value of x"),
            Var("u", 3, "Float64", "input", "continuous", "1", description="Input (slope)"),
            Var("x", 4, "Float64", "output", "continuous", description="State", deps=[], init_deps=["x0"]),
        ],
        stop_time=1.0,
        step_size=0.01,
    )


def _loop_a() -> Model:
    return Model(
        "loop_a",
        "y = u + c (direct feedthrough); with loop_b forms an algebraic loop with fixed point c/(1-g)",
        [
            TIME,
            Var("c", 1, "Float64", "parameter", "tunable", "1", description="Offset"),
            Var("u", 2, "Float64", "input", "continuous", "0", description="Input"),
            Var("y", 3, "Float64", "output", "continuous", description="y = u + c", deps=["u"], init_deps=["c", "u"]),
        ],
    )


def _loop_b() -> Model:
    return Model(
        "loop_b",
        "y = g*u (direct feedthrough); with loop_a forms an algebraic loop with fixed point c/(1-g)",
        [
            TIME,
            Var("g", 1, "Float64", "parameter", "tunable", "0.5", description="Gain"),
            Var("u", 2, "Float64", "input", "continuous", "0", description="Input"),
            Var("y", 3, "Float64", "output", "continuous", description="y = g*u", deps=["u"], init_deps=["g", "u"]),
        ],
    )


def _feedthrough() -> Model:
    def io(base: str, vr_in: int, vr_out: int, typ: str, start: str, fmi=(2, 3)) -> list[Var]:
        var = "continuous" if typ.startswith("Float") else "discrete"
        return [
            Var(f"{base}_in", vr_in, typ, "input", var, start, description=f"{typ} input", fmi=fmi),
            Var(
                f"{base}_out",
                vr_out,
                typ,
                "output",
                var,
                description=f"{typ} output = {base}_in",
                deps=[f"{base}_in"],
                init_deps=[f"{base}_in"],
                fmi=fmi,
            ),
        ]

    v = [TIME]
    v += io("real", 1, 5, "Float64", "0")
    v += io("int", 2, 6, "Int32", "0")
    v += io("bool", 3, 7, "Boolean", "false")
    v += io("string", 4, 8, "String", "")
    v += [
        Var(
            "n",
            9,
            "UInt64",
            "structuralParameter",
            "tunable",
            "3",
            min="1",
            max="8",
            description="Length of vec_in / vec_out",
            fmi=(3,),
        ),
    ]
    v += io("float32", 10, 14, "Float32", "0", fmi=(3,))
    v += io("int64", 11, 15, "Int64", "0", fmi=(3,))
    v += io("uint8", 12, 16, "UInt8", "0", fmi=(3,))
    v += [
        Var(
            "vec_in",
            13,
            "Float64",
            "input",
            "continuous",
            "0 0 0",
            dims=["n"],
            description="Float64[n] input",
            fmi=(3,),
        ),
        Var(
            "vec_out",
            17,
            "Float64",
            "output",
            "continuous",
            dims=["n"],
            description="vec_out = vec_in",
            deps=["vec_in"],
            init_deps=["vec_in"],
            fmi=(3,),
        ),
        Var(
            "mat_out",
            18,
            "Float64",
            "output",
            "continuous",
            dims=[2, 3],
            description="mat_out[i][j] = real_in*(i+1) + j (row major)",
            deps=["real_in"],
            init_deps=["real_in"],
            fmi=(3,),
        ),
    ]
    v.sort(key=lambda x: x.vr)
    return Model("feedthrough", "Every input is passed to the matching output (direct feedthrough)", v)


MODEL_SPECS = {"ode": _ode, "feedthrough": _feedthrough, "discard": _discard, "loop_a": _loop_a, "loop_b": _loop_b}


def model_spec(name: str, fmi: int) -> Model:
    """The model spec with only the variables that exist for this FMI version."""
    m = MODEL_SPECS[name]()
    m.variables = [v for v in m.variables if fmi in v.fmi]
    return m


def guid(name: str, fmi: int) -> str:
    return f"{{{uuid.uuid5(uuid.NAMESPACE_URL, f'https://astrobaby/tests/fmus/{name}/fmi{fmi}')}}}"


def binary_platform(fmi: int) -> str:
    return fmpy.platform if fmi == 2 else fmpy.platform_tuple


# --------------------------------------------------------------------------- XML


def _attrs(**kw) -> str:
    return "".join(f" {k}={quoteattr(str(v))}" for k, v in kw.items() if v is not None)


def _log_categories() -> str:
    cats = [
        ("logEvents", "Debug messages (FMI calls); only with loggingOn"),
        ("logStatusWarning", "Warnings"),
        ("logStatusDiscard", "Discarded steps"),
        ("logStatusError", "Errors"),
    ]
    return (
        "  <LogCategories>\n"
        + "".join(f"    <Category{_attrs(name=n, description=d)}/>\n" for n, d in cats)
        + "  </LogCategories>\n"
    )


def _fmi2_xml(
    m: Model, guid_: str, model_name: str, *, cs: bool = True, me: bool = False, tool: str = GENERATION_TOOL
) -> str:
    index = {v.name: i + 1 for i, v in enumerate(m.variables)}
    caps = dict(
        modelIdentifier=m.name,
        canGetAndSetFMUstate="true",
        canSerializeFMUstate="true",
        canNotUseMemoryManagementFunctions="true",
    )
    nx = sum(v.derivative is not None for v in m.variables)
    out = [
        '<?xml version="1.0" encoding="UTF-8"?>\n',
        f"<fmiModelDescription{_attrs(fmiVersion='2.0', modelName=model_name, guid=guid_, description=m.description, generationTool=tool, variableNamingConvention='flat', numberOfEventIndicators='0')}>\n",
    ]
    if me:
        out.append(f"  <ModelExchange{_attrs(**caps)}/>\n")
    if cs:
        out.append(f"  <CoSimulation{_attrs(**caps, canHandleVariableCommunicationStepSize='true')}/>\n")
    out.append(_log_categories())
    out.append(
        f"  <DefaultExperiment{_attrs(startTime='0', stopTime=repr(m.stop_time), stepSize=repr(m.step_size), tolerance='1e-10' if me else None)}/>\n"
    )
    out.append("  <ModelVariables>\n")
    for i, v in enumerate(m.variables):
        out.append(f"    <!-- index {i + 1} -->\n")
        out.append(
            f"    <ScalarVariable{_attrs(name=v.name, valueReference=v.vr, description=v.description, causality=v.causality, variability=v.variability, initial=v.initial)}>\n"
        )
        t = FMI2_TYPES[v.type]
        extra = {}
        if v.derivative:
            extra["derivative"] = index[v.derivative]
        out.append(f"      <{t}{_attrs(start=v.start, min=v.min, max=v.max, **extra)}/>\n")
        out.append("    </ScalarVariable>\n")
    out.append("  </ModelVariables>\n  <ModelStructure>\n")

    def unknowns(tag: str, items: list[tuple[Var, list[str] | None]]) -> None:
        if not items:
            return
        out.append(f"    <{tag}>\n")
        for v, deps in items:
            d = None if deps is None else " ".join(str(index[n]) for n in sorted(deps, key=index.get))
            out.append(f"      <Unknown{_attrs(index=index[v.name], dependencies=d)}/>\n")
        out.append(f"    </{tag}>\n")

    unknowns("Outputs", [(v, v.deps) for v in m.variables if v.causality == "output"])
    unknowns("Derivatives", [(v, v.deps) for v in m.variables if v.derivative])
    unknowns("InitialUnknowns", [(v, v.init_deps) for v in _initial_unknowns(m)])
    out.append("  </ModelStructure>\n</fmiModelDescription>\n")
    assert nx <= 1
    return "".join(out)


def _initial_unknowns(m: Model) -> list[Var]:
    """outputs, derivatives and states with initial approx/calculated (in variable order)"""
    states = {v.derivative for v in m.variables if v.derivative}
    res = []
    for v in m.variables:
        initial = v.initial or ("calculated" if v.causality in ("output", "local") else "exact")
        if v.causality == "independent" or initial not in ("approx", "calculated"):
            continue
        if v.causality == "output" or v.derivative or v.name in states or v.causality == "calculatedParameter":
            res.append(v)
    return res


def _fmi3_xml(m: Model, token: str, model_name: str, *, tool: str = GENERATION_TOOL, me: bool = False) -> str:
    vrs = {v.name: v.vr for v in m.variables}
    interface = (
        f"  <ModelExchange{_attrs(modelIdentifier=m.name, needsCompletedIntegratorStep='true', canGetAndSetFMUState='true', canSerializeFMUState='true')}/>\n"
        if me
        else f"  <CoSimulation{_attrs(modelIdentifier=m.name, canHandleVariableCommunicationStepSize='true', canGetAndSetFMUState='true', canSerializeFMUState='true', hasEventMode='false', canReturnEarlyAfterIntermediateUpdate='false', providesIntermediateUpdate='false')}/>\n"
    )
    out = [
        '<?xml version="1.0" encoding="UTF-8"?>\n',
        f"<fmiModelDescription{_attrs(fmiVersion='3.0', modelName=model_name, instantiationToken=token, description=m.description, generationTool=tool, variableNamingConvention='flat')}>\n",
        interface,
        _log_categories(),
        f"  <DefaultExperiment{_attrs(startTime='0', stopTime=repr(m.stop_time), stepSize=repr(m.step_size), tolerance='1e-10' if me else None)}/>\n",
        "  <ModelVariables>\n",
    ]
    for v in m.variables:
        start = None if v.type == "String" else v.start
        derivative = vrs[v.derivative] if v.derivative else None
        attrs = _attrs(
            name=v.name,
            valueReference=v.vr,
            description=v.description,
            causality=v.causality,
            variability=v.variability,
            initial=v.initial,
            start=start,
            min=v.min,
            max=v.max,
            derivative=derivative,
        )
        children = []
        if v.type == "String" and v.start is not None:
            children.append(f"      <Start{_attrs(value=v.start)}/>\n")
        for d in v.dims:
            if isinstance(d, int):
                children.append(f"      <Dimension{_attrs(start=d)}/>\n")
            else:
                children.append(f"      <Dimension{_attrs(valueReference=vrs[d])}/>\n")
        if children:
            out.append(f"    <{v.type}{attrs}>\n" + "".join(children) + f"    </{v.type}>\n")
        else:
            out.append(f"    <{v.type}{attrs}/>\n")
    out.append("  </ModelVariables>\n  <ModelStructure>\n")

    def unknowns(tag: str, items: list[tuple[Var, list[str] | None]]) -> None:
        for v, deps in items:
            d = None if deps is None else " ".join(str(vrs[n]) for n in sorted(deps, key=vrs.get))
            out.append(f"    <{tag}{_attrs(valueReference=v.vr, dependencies=d)}/>\n")

    unknowns("Output", [(v, v.deps) for v in m.variables if v.causality == "output"])
    unknowns("ContinuousStateDerivative", [(v, v.deps) for v in m.variables if v.derivative])
    unknowns("InitialUnknown", [(v, v.init_deps) for v in _initial_unknowns(m)])
    out.append("  </ModelStructure>\n</fmiModelDescription>\n")
    return "".join(out)


def _fmi1_xml(m: Model, guid_: str, model_name: str) -> str:
    """A minimal (valid) FMI 1.0 co-simulation model description (variant ``fmi1``)."""
    vs = [v for v in m.variables if v.causality in ("input", "output", "parameter")]
    out = [
        '<?xml version="1.0" encoding="UTF-8"?>\n',
        f"<fmiModelDescription{_attrs(fmiVersion='1.0', modelName=model_name, modelIdentifier=m.name, guid=guid_, generationTool=GENERATION_TOOL, numberOfContinuousStates='0', numberOfEventIndicators='0')}>\n",
        "  <ModelVariables>\n",
    ]
    for v in vs:
        causality = {"parameter": "internal"}.get(v.causality, v.causality)
        variability = "parameter" if v.causality == "parameter" else None
        out.append(
            f"    <ScalarVariable{_attrs(name=v.name, valueReference=v.vr, causality=causality, variability=variability)}>\n"
        )
        out.append(f"      <{FMI2_TYPES[v.type]}{_attrs(start=v.start)}/>\n    </ScalarVariable>\n")
    out.append(
        "  </ModelVariables>\n  <Implementation>\n    <CoSimulation_StandAlone>\n"
        '      <Capabilities canHandleVariableCommunicationStepSize="true"/>\n'
        "    </CoSimulation_StandAlone>\n  </Implementation>\n</fmiModelDescription>\n"
    )
    return "".join(out)


# --------------------------------------------------------------------------- build


def compile_binary(name: str, fmi: int, out_file: Path, *, guid_: str, defines: tuple[str, ...] = ()) -> Path:
    """Compile src/<name>.c + src/fmi<fmi>.c into a shared library."""
    out_file.parent.mkdir(parents=True, exist_ok=True)
    cmd = [
        "gcc",
        "-shared",
        "-fPIC",
        "-O2",
        "-std=gnu11",
        "-Wall",
        "-fvisibility=hidden",
        f"-DFMI_VERSION={fmi}",
        f'-DMODEL_GUID="{guid_}"',
        *[f"-D{d}" for d in defines],
        f"-I{FMI_HEADERS}",
        f"-I{SRC_DIR}",
        str(SRC_DIR / f"{name}.c"),
        str(SRC_DIR / f"fmi{fmi}.c"),
        "-o",
        str(out_file),
        "-lm",
    ]
    res = subprocess.run(cmd, capture_output=True, text=True)
    if res.returncode != 0:
        raise RuntimeError(f"gcc failed for {name} (FMI {fmi}):\n{' '.join(cmd)}\n{res.stderr}")
    return out_file


def fmu_filename(name: str, fmi: int, variant: str | None = None) -> str:
    return f"{name}{'_' + variant if variant else ''}-fmi{fmi}.fmu"


def build(name: str, fmi: int, out_dir: Path, *, variant: str | None = None) -> Path:
    """Build one FMU and return the path of ``out_dir/<name>[_<variant>]-fmi<fmi>.fmu``."""
    if name not in MODEL_SPECS:
        raise ValueError(f"unknown model {name!r}, expected one of {MODELS}")
    if fmi not in (2, 3):
        raise ValueError(f"fmi must be 2 or 3, not {fmi!r}")
    if variant is not None and variant not in VARIANTS:
        raise ValueError(f"unknown variant {variant!r}, expected one of {VARIANTS}")
    if variant in ME_VARIANTS and name != "ode":
        raise ValueError(f"variant {variant!r} exists only for the 'ode' model")

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    target = out_dir / fmu_filename(name, fmi, variant)
    model_name = name + (f"_{variant}" if variant else "")

    if variant == "not_a_zip":
        target.write_text("This is not an FMU, just a text file with a .fmu extension.\n")
        return target

    m = model_spec(name, fmi)
    g = guid(name, fmi)
    xml_guid = g
    defines: tuple[str, ...] = ()
    if variant == "guid_mismatch":
        xml_guid = f"{{{uuid.uuid5(uuid.NAMESPACE_URL, f'https://astrobaby/tests/fmus/{name}/wrong')}}}"
    elif variant == "fail_instantiate":
        defines = ("FAIL_INSTANTIATE",)
    elif variant == "terminate":
        defines = (f"TERMINATE_AFTER={TERMINATE_AFTER}",)
    elif variant in CRASHES:
        defines = (f"CRASH_AFTER={CRASH_AFTER}", f"CRASH_{variant.upper()}")
    elif variant == "me_terminate_step":
        defines = (f"TERMINATE_AT_STEP={TERMINATE_AT}",)
    elif variant == "me_terminate_event":
        defines = (f"TERMINATE_AT_EVENT={TERMINATE_AT}",)

    if variant == "fmi1":
        xml = _fmi1_xml(m, g, model_name)
    elif fmi == 2:
        me_only = variant in ME_VARIANTS
        xml = _fmi2_xml(m, xml_guid, model_name, cs=not me_only, me=me_only)
    else:
        me_only = variant in ME_VARIANTS
        xml = _fmi3_xml(m, xml_guid, model_name, me=me_only)
        if me_only:
            defines = (*defines, "MODEL_EXCHANGE")

    with tempfile.TemporaryDirectory(prefix=f"fmu-{model_name}-") as tmp:
        root = Path(tmp) / "fmu"
        root.mkdir()
        if variant != "no_model_description":
            (root / "modelDescription.xml").write_text(xml, encoding="utf-8")
        platform = fmpy.platform if variant == "fmi1" else binary_platform(fmi)
        if variant == "no_binary":
            other = "win64" if fmi == 2 else "x86_64-windows"
            (root / "binaries" / other).mkdir(parents=True)
            (root / "binaries" / other / "dummy.dll").write_text("placeholder, not a real binary\n")
        elif variant == "garbage_binary":
            (root / "binaries" / platform).mkdir(parents=True)
            (root / "binaries" / platform / f"{m.name}.so").write_bytes(bytes(range(256)) * 16)
        else:
            library = f"{m.name}_renamed.so" if variant == "wrong_identifier" else f"{m.name}.so"
            compile_binary(
                name,
                2 if variant == "fmi1" else fmi,
                root / "binaries" / platform / library,
                guid_=g,
                defines=defines,
            )
        tmp_zip = Path(tmp) / target.name
        with zipfile.ZipFile(tmp_zip, "w", zipfile.ZIP_DEFLATED) as zf:
            for p in sorted(root.rglob("*")):
                zf.write(p, p.relative_to(root).as_posix())
        shutil.move(str(tmp_zip), target)
    return target


def all_targets() -> list[tuple[str, int, str | None]]:
    """(name, fmi, variant) of everything ``build_all`` builds."""
    targets: list[tuple[str, int, str | None]] = [(n, f, None) for n in MODELS for f in (2, 3)]
    for variant in VARIANTS:
        for f in (2, 3):
            targets.append(("ode", f, variant))
    return targets


def build_all(out_dir: Path, *, jobs: int | None = None) -> dict[tuple[str, int, str | None], Path]:
    """Build all models for FMI 2 and 3 and all broken variants of ``ode`` (in parallel)."""
    targets = all_targets()
    with ThreadPoolExecutor(max_workers=jobs) as ex:
        paths = list(ex.map(lambda t: build(t[0], t[1], out_dir, variant=t[2]), targets))
    return dict(zip(targets, paths))


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 1 or argv[0] in ("-h", "--help"):
        print(__doc__.strip().splitlines()[0])
        print("usage: python tests/fmus/build.py OUT_DIR")
        return 2
    for (_, _, _), path in build_all(Path(argv[0])).items():
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
