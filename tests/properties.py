"""What the property-based tests ask of every command: exit 0, or 2 with one line (docs/reliability.md).

:func:`cli` runs ``astrobaby ARGS`` in the test's own process and checks the answer; the tests of
scenarios (``test_scenario_properties.py``), FMUs (``test_fmu_properties.py``) and knowledge bases
(``test_kb_properties.py``) feed it their random input.  :data:`SETTINGS` fixes the examples
(``derandomize=True``, no example database); ``ASTROBABY_FUZZ_EXAMPLES`` asks for more.
"""

import contextlib
import faulthandler
import io
import os
import resource
import time
import warnings
from pathlib import Path

from hypothesis import HealthCheck, settings

from astrobaby.cosim.cli import main

#: examples per test, when set (``ASTROBABY_FUZZ_EXAMPLES=5000``); else each test's default
EXAMPLES = int(os.environ.get("ASTROBABY_FUZZ_EXAMPLES", "0")) or None
SETTINGS = settings(
    derandomize=True,
    database=None,
    deadline=5000,  # ms per example: a refused file is refused at once, a valid one builds its components
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)


def examples(default: int) -> int:
    return EXAMPLES or default


#: a command still running after this many seconds is a hang: the test process ends, printing where it was
HANG = 60


def cli(args: list[str], warned: list[str] | None = None, seconds: float = 3.0) -> tuple[int, str, str]:
    """``astrobaby ARGS`` in this process: exit code, stdout, stderr -- one line on stderr if it failed, no
    traceback, in under ``seconds`` and a few hundred MB; and no warning (more lines on stderr), unless
    ``warned`` is given, which then collects them.  A command that hangs (in native code too) ends the
    process after :data:`HANG` seconds with the traceback of every thread."""
    out, err = io.StringIO(), io.StringIO()
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss  # KiB
    t0 = time.perf_counter()
    faulthandler.dump_traceback_later(HANG, exit=True)
    try:
        with (
            contextlib.redirect_stdout(out),
            contextlib.redirect_stderr(err),
            warnings.catch_warnings(record=True) as seen,
        ):
            warnings.simplefilter("always")
            code = main(args)
    finally:
        faulthandler.cancel_dump_traceback_later()
    took = time.perf_counter() - t0
    grown = (resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - peak) / 1024
    out, err = out.getvalue(), err.getvalue()
    assert code in (0, 2), (code, err)
    if code == 2:
        assert err.startswith("astrobaby: error: ") and err.count("\n") == 1, err
        assert "Traceback" not in err
    messages = [f"{Path(w.filename).name}:{w.lineno}: {w.message}" for w in seen]
    if warned is None:
        assert not messages, messages
    else:
        warned += messages
    assert took < seconds, took
    assert grown < 300, f"peak memory grew by {grown:.0f} MB"
    return code, out, err
