"""Every example runs headless and produces its output."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


@pytest.mark.parametrize("script", ["pcfs_landing.py"])
def test_example_runs(script, tmp_path):
    out = tmp_path / "plot.png"
    proc = subprocess.run(
        [sys.executable, str(EXAMPLES / script), "--headless", "--out", str(out)],
        capture_output=True,
        text=True,
        check=False,
        timeout=600,
    )
    assert proc.returncode == 0, proc.stderr
    assert "pi" in proc.stdout and out.stat().st_size > 10_000
