import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(Path(__file__).resolve().parent))

import slaves  # noqa: E402,F401  (registers the test-* component types)
from policies import with_defaults, with_learner  # noqa: E402


@pytest.fixture
def root() -> Path:
    return ROOT


@pytest.fixture(scope="session")
def quick_3d_run(tmp_path_factory) -> Path:
    """A results folder of beacon.yaml with its first generalization over 1500 schemata (not 6000), 4000
    steps: at step 3200 the learner finds both angles (x1 yaw, x2 pitch) and passes each to a finer level
    of its own (``decomposition.mode: parallel``), and by step 3500 each of the three levels commands a
    channel (600 schemata passed the goals at step 1200, with too few random trials for the attention to
    give the finer levels a channel within 8000 steps).  Read it, do not write into it (copy it first)."""
    from astrobaby.cosim.cli import main

    tmp = tmp_path_factory.mktemp("quick3d")
    scenario = tmp / "beacon.yaml"
    scenario.write_text(
        with_learner(
            with_defaults((ROOT / "scenarios" / "beacon.yaml").read_text(), "generalization"),
            "generalization: {min_schemata: 1500}",
        )
    )
    out = tmp / "run"
    assert main(["run", str(scenario), "-o", str(out), "--steps", "4000", "--no-progress"]) == 0
    return out


def _load_builder():
    import importlib.util

    spec = importlib.util.spec_from_file_location("testfmu_build", ROOT / "tests" / "fmus" / "build.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="session")
def build_fmu(tmp_path_factory):
    """``build_fmu(name, fmi, variant=None) -> Path``: the project's test FMUs, built once per session."""
    builder = _load_builder()
    out = tmp_path_factory.mktemp("fmus")
    cache: dict = {}

    def build(name: str, fmi: int, variant: str | None = None) -> Path:
        key = (name, fmi, variant)
        if key not in cache:
            cache[key] = builder.build(name, fmi, out, variant=variant)
        return cache[key]

    return build


@pytest.fixture(scope="session")
def thruster_root(tmp_path_factory) -> Path:
    """A copy of ``scenarios/`` next to ``fmus/build/`` holding the C plant FMUs, as
    ``python fmus/thruster/build.py`` makes them (FMI 2 and 3, and their ``no_reset`` variants),
    so that the shipped scenarios' ``../fmus/build/...`` paths resolve."""
    import importlib.util
    import shutil

    spec = importlib.util.spec_from_file_location("thruster_build", ROOT / "fmus" / "thruster" / "build.py")
    builder = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = builder
    spec.loader.exec_module(builder)
    root = tmp_path_factory.mktemp("thruster")
    shutil.copytree(ROOT / "scenarios", root / "scenarios")
    for fmi in (2, 3):
        for variant in (None, "no_reset"):
            builder.build(fmi, root / "fmus" / "build", variant=variant)
    return root


@pytest.fixture(scope="session")
def built_root(thruster_root) -> Path:
    """``thruster_root`` plus the Exudyn plant exported as ``fmus/build/AstroBabyPlant.fmu``
    (``astrobaby export plant scenarios/beacon_planar.yaml``), so that every shipped scenario's
    FMU path resolves."""
    from astrobaby.cosim.cli import main

    out = thruster_root / "fmus" / "build" / "AstroBabyPlant.fmu"
    assert main(["export", "plant", str(thruster_root / "scenarios" / "beacon_planar.yaml"), "-o", str(out)]) == 0
    return thruster_root
