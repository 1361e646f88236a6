"""An FMU's Linux binary (an ELF shared library) checked before it is loaded.

``dlopen`` refuses a file that is not a library for this machine with a message (``invalid ELF
header``), but it maps the segments a library's header names without checking that the file holds
them: a library cut short (a truncated download, a damaged zip member) is mapped, and the first
touch of a missing page ends the process with SIGBUS -- no message, no summary.
:func:`elf_problem` reads the header and the program headers of a 64-bit ELF file (fmpy's Linux
platforms, ``linux64``, ``x86_64-linux``, ``aarch64-linux``, are 64-bit) and says in a few words
why it cannot be loaded whole, before ``dlopen`` sees it.  It checks the structure only: a library
whose code or dynamic section is damaged can still load and then crash the process that loaded it.
"""

from __future__ import annotations

import struct
import sys
from pathlib import Path

__all__ = ["elf_problem"]

_PT_LOAD = 1


def elf_problem(path: Path) -> str | None:
    """Why the 64-bit ELF file ``path`` cannot be loaded whole (a few words), or None -- also for a
    file that is no such ELF file, which ``dlopen`` refuses with its own message (``invalid ELF
    header``, ``wrong ELF class``)."""
    data = Path(path).read_bytes()
    if data[:6] != b"\x7fELF\x02" + (b"\x01" if sys.byteorder == "little" else b"\x02"):
        return None
    order = "<" if sys.byteorder == "little" else ">"
    if len(data) < 64:
        return f"is cut short ({len(data)} bytes, less than an ELF header)"
    e_phoff, e_shoff, _, _, e_phentsize, e_phnum, e_shentsize, e_shnum = struct.unpack_from(
        order + "QQIHHHHH", data, 32
    )
    if e_phentsize != 56 or e_phoff + e_phnum * 56 > len(data):
        return f"is cut short or damaged (its program headers lie beyond its {len(data)} bytes)"
    for k in range(e_phnum):
        p_type, _, p_offset, _, _, p_filesz, _, _ = struct.unpack_from(order + "IIQQQQQQ", data, e_phoff + k * 56)
        if p_type == _PT_LOAD and p_offset + p_filesz > len(data):
            return f"is cut short (segment {k} ends at byte {p_offset + p_filesz}, the file has {len(data)})"
    if e_shnum and e_shoff + e_shnum * e_shentsize > len(data):
        return f"is cut short (its section headers end at byte {e_shoff + e_shnum * e_shentsize}, it has {len(data)})"
    return None
