"""Parameters of the ``fmu`` component type, and FMUs installed by Python packages."""

from __future__ import annotations

from collections.abc import Mapping
from importlib import metadata
from pathlib import Path
from typing import Any, Literal

import pydantic

from ..params import Params

__all__ = ["FmuParams", "package_file"]


class FmuParams(Params):
    """Parameters of an ``fmu`` component (see :mod:`astrobaby.cosim.fmu`).

    ``isolate: true`` runs the FMU in a child process of its own
    (:mod:`astrobaby.cosim.fmu.isolated`): a crash or a hang there ends the run with one
    line instead of taking the master down.  ``step_timeout`` (s, isolated FMUs only)
    bounds every FMI call of that process -- setup (loading the binary, instantiation,
    initialization), each step, each get and set; None, the default, waits as long as a
    call takes, since only the scenario's author knows how long a correct call of a
    given FMU may take (SIGINT and SIGTERM stop a run whose FMU hangs either way).
    """

    fmu: str
    start: dict[str, Any] = {}
    vectors: bool = True
    build_command: str | None = None
    logging: bool = False
    tolerance: float | None = None
    interface: Literal["cs", "me"] | None = None
    isolate: bool = False
    step_timeout: float | None = pydantic.Field(None, gt=0)

    @pydantic.field_validator("step_timeout")
    @classmethod
    def _timeout_needs_isolation(cls, value: float | None, info: pydantic.ValidationInfo) -> float | None:
        if value is not None and not info.data.get("isolate"):
            raise ValueError("needs isolate: true (an FMU in the master's process cannot be stopped)")
        return value

    @pydantic.field_validator("fmu", mode="before")
    @classmethod
    def _installed(cls, value: Any) -> Any:
        return package_file(value) if isinstance(value, Mapping) else value


def package_file(where: Mapping[str, Any]) -> str:
    """The path of a file installed by a Python distribution: ``{package: NAME, path: FILE}``.

    ``NAME`` is the distribution's name as pip knows it (``crane-fmu``),
    ``FILE`` the path among its installed files (``examples/HarmonicOscillator6D.fmu``).
    A ``ValueError`` says what is missing.
    """
    if set(where) != {"package", "path"} or not all(isinstance(v, str) for v in where.values()):
        raise ValueError("give a path, or {package: NAME, path: FILE} for a file installed by a Python package")
    name, path = where["package"], where["path"]
    try:
        dist = metadata.distribution(name)
    except metadata.PackageNotFoundError:
        raise ValueError(f"no installed package {name!r} (pip install {name})") from None
    located = Path(str(dist.locate_file(path)))
    if not located.is_file():
        fmus = sorted(str(f) for f in dist.files or () if f.name.endswith(".fmu"))
        raise ValueError(f"package {name!r} has no file {path!r}; its FMUs: {', '.join(fmus) or 'none'}")
    return str(located)
