"""Every Python block of the README runs as pasted (issue 18 point 13), from the repository root
as a user's clone has it, each in a fresh interpreter: a block that needs a name another block
defined fails here."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
BLOCKS = re.findall(r"```python\n(.*?)```", (ROOT / "README.md").read_text(), re.S)


def test_the_readme_has_python_blocks():
    assert len(BLOCKS) >= 6


@pytest.mark.parametrize("index", range(len(BLOCKS)))
def test_readme_python_block_runs_as_pasted(index, tmp_path):
    script = tmp_path / f"block_{index}.py"
    script.write_text(BLOCKS[index])
    env = dict(os.environ, MPLBACKEND="Agg")
    # a working folder of its own (what a block writes stays there) with the clone's relative paths
    work = tmp_path / "clone"
    work.mkdir()
    (work / "tests").symlink_to(ROOT / "tests")
    proc = subprocess.run([sys.executable, str(script)], cwd=work, env=env, capture_output=True, text=True,
                          timeout=600)
    assert proc.returncode == 0, f"README block {index} failed:\n{BLOCKS[index]}\n{proc.stderr[-3000:]}"
