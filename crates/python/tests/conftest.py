"""Shared helpers: the checkout's root and the command line the Python results are held to.

The CLI is run as the README runs it, ``cargo xtask ...`` from the checkout's root (the same
build CI has just made for ``cargo test --workspace``); set EXTENSOR_XTASK to the path of a
built xtask binary to run that instead.
"""

import os
import shlex
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[3]


def xtask(*args: str) -> subprocess.CompletedProcess:
    """Runs one xtask command from the checkout's root; fails the test with its stderr."""
    binary = os.environ.get("EXTENSOR_XTASK")
    command = [binary] if binary else ["cargo", "xtask"]
    command += [str(a) for a in args]
    done = subprocess.run(command, cwd=ROOT, capture_output=True, text=True)
    if done.returncode != 0:
        pytest.fail(f"{shlex.join(command)} exited {done.returncode}:\n{done.stderr}")
    return done


@pytest.fixture
def root() -> Path:
    return ROOT
