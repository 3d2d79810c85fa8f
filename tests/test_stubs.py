"""The `.pyi` stubs of the native module match it (mypy.stubtest), so type checkers see the real API."""

import subprocess
import sys

import pytest


def test_core_stubs_match_the_native_module():
    pytest.importorskip("mypy.stubtest")
    p = subprocess.run(
        [sys.executable, "-m", "mypy.stubtest", "offroad._core"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert p.returncode == 0, p.stdout + p.stderr
