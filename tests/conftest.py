"""Shared test configuration (markers are declared in pyproject.toml) and fixtures."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _run_both_ways(script: str, entry: str) -> tuple[Any, Any]:
    """Run ``script`` as plain Python (NUMBA_DISABLE_JIT=1, in a subprocess: the flag is read
    at import) and call its function ``entry`` here, compiled. The script prints its result as
    JSON on its last line when run as a program."""
    env = dict(os.environ, NUMBA_DISABLE_JIT="1")
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), env.get("PYTHONPATH", "")])
    proc = subprocess.run([sys.executable, "-c", script], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=120, check=False)
    assert proc.returncode == 0, proc.stderr
    plain = json.loads(proc.stdout.strip().splitlines()[-1])
    ns: dict[str, Any] = {"__name__": "jit_comparison_script"}
    exec(compile(script, "<jit_comparison_script>", "exec"), ns)
    return plain, ns[entry]()


@pytest.fixture
def plain_and_jit() -> Callable[[str, str], tuple[Any, Any]]:
    """``plain_and_jit(script, entry) -> (result without JIT, result with JIT)``."""
    return _run_both_ways


# Test modules that share one per-process build (tests/regression/tiny_report.py) run on one
# pytest-xdist worker, so that the build happens once; every other module is a group of its
# own (with ``--dist loadgroup``, pyproject.toml: a module's tests stay together and its
# module-scoped fixtures run once).
SHARED_WORKER = {"test_report_tiny.py": "tiny_quick_report",
                 "test_report_browser.py": "tiny_quick_report"}


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    for item in items:
        group = SHARED_WORKER.get(item.path.name, str(item.path))
        item.add_marker(pytest.mark.xdist_group(group))
