"""A watchdog for this folder: a test that hangs dumps every thread's stack and ends the run.

``SOFTGL_HANG_AFTER`` sets the seconds any one test may take (600 by
default: compile time under NUMBA_BOUNDSCHECK=1 on a slow machine fits
easily); 0 turns the watchdog off (e.g. for ``HYPOTHESIS_PROFILE=lots``).
"""

import faulthandler
import os
import sys

import pytest

HANG_AFTER = float(os.environ.get("SOFTGL_HANG_AFTER", "600"))


@pytest.fixture(autouse=True)
def _hang_watchdog():
    if HANG_AFTER > 0:
        faulthandler.dump_traceback_later(HANG_AFTER, exit=True, file=sys.stderr)
    yield
    if HANG_AFTER > 0:
        faulthandler.cancel_dump_traceback_later()
