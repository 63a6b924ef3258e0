"""Shared by the fuzz tests (test_fuzz_scene.py, test_fuzz_cli.py): their count of inputs."""

from __future__ import annotations

import pytest


def report_fuzz_count(request: pytest.FixtureRequest, label: str, what: str,
                      tried: dict[str, int], tracebacks: dict[str, int]) -> None:
    """Show on the terminal (not captured) how many generated inputs a fuzz module tried and
    how many got a traceback, by category: the figure the reliability note reports."""
    total = sum(tried.values())
    line = (f"{label}: {total} generated {what} tried, {sum(tracebacks.values())} tracebacks "
            f"({', '.join(f'{k} {v}' for k, v in sorted(tried.items()))})")
    plugins = request.config.pluginmanager
    reporter, capture = plugins.getplugin("terminalreporter"), plugins.getplugin("capturemanager")
    if reporter is not None and capture is not None:
        with capture.global_and_fixture_disabled():
            reporter.write_line(line)
