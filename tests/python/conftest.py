"""Session-wide settings of the Python tests.

After all tests had passed, one full run in a fresh clone aborted during interpreter
shutdown with glibc's "corrupted double-linked list" (1 of 4 full runs). The cause is
outside this project, in pythonfmu 0.7.0's C++ export library, which every pythonfmu FMU
embeds (cosim/Wheel.py, AircraftBrake.py and AntiSkid.py, loaded by test_cosim.py,
test_port.py and others): at exit, its destructor `onLibraryUnload` calls
`finalizePythonInterpreter`, which assigns to the namespace-scope `std::shared_ptr<PyState> pyState` after that
object's own static destructor has already run and freed its control block, and so reads
and decrements a counter in freed (possibly reused) heap memory. valgrind shows it with
the valve FMU and Wheel.fmu in one process ("Invalid read of size 4 at
finalizePythonInterpreter (in .../Wheel.so), by _dl_fini ... 8 bytes inside a block of
size 128 free'd by __run_exit_handlers, alloc'd by pythonfmu::createInstance"); the valve
FMU alone adds no memcheck error to the interpreter's own (TESTING.md, "The shutdown
abort", gives the commands and outputs; test_shutdown.py keeps the valve FMU's exit clean).

So the session ends with the test result without running the exit handlers, and a crash
in pythonfmu's library at shutdown cannot turn a passed run into a failed one, nor a failed run
into a passed one.
"""

import os
import sys

import pytest

_exit_status = {}


def pytest_sessionfinish(session: pytest.Session, exitstatus: int) -> None:
    _exit_status["code"] = int(exitstatus)


def pytest_unconfigure(config: pytest.Config) -> None:
    if "code" in _exit_status:
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(_exit_status["code"])
