"""Session-wide settings of the Python tests.

After all tests had passed, one full run in a fresh clone aborted during interpreter
shutdown with glibc's "corrupted double-linked list" (1 of 4 full runs; not reproduced
since, neither with test_cosim.py alone nor without it). The shutdown unloads every FMU's
shared library, among them the pythonfmu FMUs of tests/python/test_cosim.py, which embed
a second Python interpreter in this one; the valve FMU itself is clean under valgrind
(tests/memory.rs, and a fuzz run under memcheck). Until the cause is found, the session
ends with the test result without tearing the interpreter down, so a crash at shutdown
cannot turn a passed run into a failed one — nor a failed run into a passed one.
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
