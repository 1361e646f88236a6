"""The FMI boundary: open an FMU with fmpy, read its model description, and
move values through prepared value-reference and value buffers.

This is the only module that talks to fmpy's raw classes (``FMU2Slave``,
``FMU3Slave``).  Every problem with an FMU file becomes one
:class:`~astrobaby.cosim.errors.FmuError` line naming the FMU and the cause; fmpy's
exceptions are chained with ``from``.
"""

from __future__ import annotations

import ctypes
import shutil
import sys
import tempfile
import zipfile
import zlib
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from fmpy import platform, platform_tuple, sharedLibraryExtension
from fmpy.fmi1 import FMICallException
from fmpy.model_description import ModelDescription, ModelVariable, read_model_description

from .elf import elf_problem
from .errors import FmuError

__all__ = ["open_fmu", "OpenedFmu", "Accessor", "ValuePlan", "accessors", "kind_of", "check"]


@dataclass
class OpenedFmu:
    """An FMU file, checked and extracted."""

    path: Path
    md: ModelDescription
    unzipdir: Path
    version: int  # 2 or 3
    kind: str  # "cs" or "me"

    def cleanup(self) -> None:
        shutil.rmtree(self.unzipdir, ignore_errors=True)


def open_fmu(path: str | Path, kind: str | None = None) -> OpenedFmu:
    """Check and extract an FMU; :class:`FmuError` naming the cause.

    ``kind``: ``"cs"`` (co-simulation), ``"me"`` (model exchange) or None for
    co-simulation when the FMU has it, else model exchange.
    """
    path = Path(path)
    where = f"FMU {path}"
    if not path.is_file():
        raise FmuError(f"{where}: no such file")
    if not zipfile.is_zipfile(path):
        raise FmuError(f"{where}: not an FMU (not a zip file)")
    try:
        with zipfile.ZipFile(path) as z:
            names = set(z.namelist())
    except (zipfile.BadZipFile, OSError, ValueError) as exc:
        raise FmuError(f"{where}: not an FMU (a damaged zip file: {' '.join(str(exc).split())})") from exc
    if "modelDescription.xml" not in names:
        raise FmuError(f"{where}: not an FMU (no modelDescription.xml in the zip)")
    try:
        md = read_model_description(str(path), validate=False)
    except Exception as exc:
        raise FmuError(f"{where}: invalid modelDescription.xml: {exc}") from exc
    version = md.fmiMajorVersion if md.fmiVersion else 0
    if version not in (2, 3):
        raise FmuError(f"{where}: FMI version {md.fmiVersion} is not supported (2.0 and 3.0 are)")
    kind = kind or ("cs" if md.coSimulation else "me" if md.modelExchange else None)
    iface = {"cs": md.coSimulation, "me": md.modelExchange}.get(kind)
    if iface is None:
        have = [
            k
            for k, v in (
                ("co-simulation", md.coSimulation),
                ("model exchange", md.modelExchange),
                ("scheduled execution", md.scheduledExecution),
            )
            if v
        ]
        raise FmuError(
            f"{where}: unsupported FMU kind: it offers {', '.join(have) or 'no interface'}, "
            "this master runs co-simulation and model exchange"
        )
    plat = platform if version == 2 else platform_tuple
    lib = f"binaries/{plat}/{iface.modelIdentifier}{sharedLibraryExtension}"
    if lib not in names:
        raise FmuError(f"{where}: {_missing_binary(names, plat, iface.modelIdentifier)}")
    unzipdir = Path(tempfile.mkdtemp(prefix="astrobaby-fmu-"))
    try:
        with zipfile.ZipFile(path) as z:
            z.extractall(unzipdir)
    except (zipfile.BadZipFile, zlib.error, OSError, EOFError, ValueError) as exc:  # a member's data is damaged
        shutil.rmtree(unzipdir, ignore_errors=True)
        raise FmuError(f"{where}: not an FMU (a damaged zip file: {' '.join(str(exc).split())})") from exc
    problem = elf_problem(unzipdir / lib) if sharedLibraryExtension == ".so" else None
    if problem:  # dlopen would map it, and a page beyond its end is a SIGBUS: no message at all
        shutil.rmtree(unzipdir, ignore_errors=True)
        raise FmuError(f"{where}: its binary {lib} {problem}")
    return OpenedFmu(path, md, unzipdir, version, kind)


def _missing_binary(names: set[str], plat: str, model_identifier: str) -> str:
    """Why ``binaries/<plat>/<model_identifier>.so`` is not among the files ``names`` of an FMU, in one line."""
    lib = f"{model_identifier}{sharedLibraryExtension}"
    here = sorted(
        n.rpartition("/")[2] for n in names if n.startswith(f"binaries/{plat}/") and n.endswith(sharedLibraryExtension)
    )
    if here:
        return (
            f"its binary for {plat} is {', '.join(here)}, but the model identifier in modelDescription.xml is "
            f"{model_identifier!r} (the binary must be named {lib})"
        )
    found = sorted({n.split("/")[1] for n in names if n.startswith("binaries/") and n.count("/") >= 2})
    return f"no binary for this platform (binaries/{plat}/{lib} missing; it has: {', '.join(found) or 'no binaries'})"


def kind_of(var: ModelVariable) -> str:
    """Our causality of an FMI variable."""
    c = var.causality
    if c in ("parameter", "calculatedParameter", "structuralParameter"):
        return "parameter"
    if c in ("input", "output"):
        return c
    return "local"


_REAL = {"Real", "Float64", "Float32"}
_INT = {"Integer", "Enumeration", "Int8", "UInt8", "Int16", "UInt16", "Int32", "UInt32", "Int64", "UInt64"}


def value_type(var: ModelVariable) -> str | None:
    """``real``/``integer``/``boolean``/``string``, or None for types we do not exchange."""
    t = var.type
    if t in _REAL:
        return "real"
    if t in _INT:
        return "integer"
    if t == "Boolean":
        return "boolean"
    if t == "String":
        return "string"
    return None  # Binary, Clock


@dataclass(frozen=True)
class Accessor:
    """Raw (ctypes) get/set functions of one FMI type and its C value type.

    fmpy's wrappers (``fmu.fmi2GetReal``) cost a Python call and a status check
    each; the hot path calls the C functions directly and checks the status itself.
    """

    get: object
    set: object
    get_name: str
    set_name: str
    ctype: type
    version: int


def accessors(fmu, version: int) -> dict[str, Accessor]:
    """Accessors by FMI type name for an fmpy ``FMU2Slave``/``FMU3Slave``/``FMU2Model``."""
    c = ctypes
    raw = fmu._functions
    if version == 2:
        table = {
            "Real": ("Real", c.c_double),
            "Integer": ("Integer", c.c_int),
            "Enumeration": ("Integer", c.c_int),
            "Boolean": ("Boolean", c.c_int),
            "String": ("String", c.c_char_p),
        }
        return {
            k: Accessor(raw[f"fmi2Get{n}"], raw[f"fmi2Set{n}"], f"fmi2Get{n}", f"fmi2Set{n}", t, 2)
            for k, (n, t) in table.items()
        }
    table = {
        "Float64": c.c_double,
        "Float32": c.c_float,
        "Int8": c.c_int8,
        "UInt8": c.c_uint8,
        "Int16": c.c_int16,
        "UInt16": c.c_uint16,
        "Int32": c.c_int32,
        "UInt32": c.c_uint32,
        "Int64": c.c_int64,
        "UInt64": c.c_uint64,
        "Boolean": c.c_bool,
        "String": c.c_char_p,
    }
    out = {
        k: Accessor(raw[f"fmi3Get{k}"], raw[f"fmi3Set{k}"], f"fmi3Get{k}", f"fmi3Set{k}", t, 3)
        for k, t in table.items()
    }
    out["Enumeration"] = out["Int64"]
    return out


def check(status: int, function: str) -> None:
    """Raise fmpy's ``FMICallException`` for a status worse than warning."""
    if status > 1:
        raise FMICallException(function=function, status=status)


class _Group:
    """Variables of one FMI type read or written in one call (arguments bound once)."""

    def __init__(self, acc: Accessor, component, vrs: list[int], n_values: int):
        self.acc = acc
        self.vrs = (ctypes.c_uint * len(vrs))(*vrs)
        self.buf = (acc.ctype * n_values)()
        self.text = acc.ctype is ctypes.c_char_p
        self.double = acc.ctype is ctypes.c_double  # float in, float out: no conversion needed
        self.view = None if self.text else np.ctypeslib.as_array(self.buf)
        args = (component, self.vrs, len(vrs), self.buf)
        self.args = args if acc.version == 2 else args + (n_values,)
        self.items: list[tuple[int, int, int, bool]] = []  # (position, offset, count, is_vector)


class ValuePlan:
    """Prepared calls that get or set a fixed list of variables (built once, run every step).

    ``variables`` are fmpy model variables, or tuples of FMI 2 scalars of one
    type that make one vector (``x[0]``, ``x[1]``, ...); ``sizes`` their element
    counts (FMI 3 arrays are flattened row-major).  Build it after
    instantiation: the instance pointer is bound into the calls.
    """

    def __init__(
        self,
        fmu,
        accs: dict[str, Accessor],
        variables: Sequence[ModelVariable | tuple[ModelVariable, ...]],
        sizes: Sequence[int],
        vector: Sequence[bool],
    ):
        by_type: dict[str, list[tuple[int, tuple[ModelVariable, ...], int, bool]]] = {}
        for pos, (v, n, vec) in enumerate(zip(variables, sizes, vector)):
            elements = v if isinstance(v, tuple) else (v,)
            by_type.setdefault(elements[0].type, []).append((pos, elements, n, vec))
        self.groups: list[_Group] = []
        self.n = len(variables)
        for t, members in by_type.items():
            g = _Group(
                accs[t], fmu.component, [e.valueReference for m in members for e in m[1]], sum(m[2] for m in members)
            )
            off = 0
            for pos, _, n, vec in members:
                g.items.append((pos, off, n, vec))
                off += n
            self.groups.append(g)
        #: float64 values only, in one call: :meth:`get_bytes` and :meth:`set_bytes` move them as bytes
        self.packed = len(self.groups) == 1 and self.groups[0].double and sys.byteorder == "little"

    def get_bytes(self) -> bytes:
        """The values as float64 bytes in order, what ``struct`` packs as ``"<d…"`` (a :attr:`packed` plan)."""
        g = self.groups[0]
        status = g.acc.get(*g.args)
        if status > 1:
            check(status, g.acc.get_name)
        return bytes(g.buf)

    def set_bytes(self, data: bytes, offset: int = 0) -> None:
        """Set the values from float64 bytes in order, from ``offset`` to the end of ``data`` (a :attr:`packed` plan)."""
        g = self.groups[0]
        size = ctypes.sizeof(g.buf)
        if len(data) - offset != size:
            raise ValueError(f"{len(data) - offset} bytes for {size // 8} float64 values")
        ctypes.memmove(g.buf, data[offset:], size)
        status = g.acc.set(*g.args)
        if status > 1:
            check(status, g.acc.set_name)

    def get(self) -> list:
        out = [None] * self.n
        for g in self.groups:
            status = g.acc.get(*g.args)
            if status > 1:
                check(status, g.acc.get_name)
            buf = g.buf
            if g.text:
                for pos, off, n, vec in g.items:
                    vals = [b.decode("utf-8") if b is not None else "" for b in buf[off : off + n]]
                    out[pos] = vals if vec else vals[0]
                continue
            for pos, off, n, vec in g.items:
                out[pos] = g.view[off : off + n].copy() if vec else buf[off]
        return out

    def set(self, values: Sequence) -> None:
        for g in self.groups:
            buf = g.buf
            for pos, off, n, vec in g.items:
                v = values[pos]
                if g.text:
                    for k, s in enumerate(v if vec else [v]):
                        buf[off + k] = str(s).encode("utf-8")
                elif vec:
                    g.view[off : off + n] = v
                elif g.double:
                    buf[off] = v
                else:
                    g.view[off] = v  # numpy converts (1.0 -> 1 for an integer input)
            status = g.acc.set(*g.args)
            if status > 1:
                check(status, g.acc.set_name)
