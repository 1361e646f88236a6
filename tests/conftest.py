import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(Path(__file__).resolve().parent))

import slaves  # noqa: E402,F401  (registers the test-* component types)


@pytest.fixture
def root() -> Path:
    return ROOT


def _load_builder():
    import importlib.util

    spec = importlib.util.spec_from_file_location("testfmu_build", ROOT / "tests" / "fmus" / "build.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module          # dataclasses look their module up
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
