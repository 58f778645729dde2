"""`cmsim bench` says what it runs on a terminal and nothing extra in a pipe."""

import os
import pty
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = [pytest.mark.slow, pytest.mark.skipif(sys.platform == "win32", reason="a pseudo-terminal")]

ARGS = [sys.executable, "-m", "cmsim", "bench", "--only", "mesh table"]
ENV = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[1])}


def test_progress_on_a_terminal():
    leader, follower = pty.openpty()
    try:
        proc = subprocess.run(ARGS, stdout=subprocess.PIPE, stderr=follower, env=ENV, timeout=300, check=False)
        os.close(follower)
        follower = -1
        chunks = []
        while True:
            try:
                data = os.read(leader, 4096)
            except OSError:  # the terminal closed
                break
            if not data:
                break
            chunks.append(data)
    finally:
        if follower >= 0:
            os.close(follower)
        os.close(leader)
    err = b"".join(chunks).decode()
    assert proc.returncode == 0
    assert "[1/1] mesh table" in err and "benchmarks done in" in err
    assert "mesh_table_s = " in proc.stdout.decode()


def test_quiet_in_a_pipe():
    proc = subprocess.run(ARGS, capture_output=True, text=True, env=ENV, timeout=300, check=False)
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr == ""
    assert "mesh table: mesh_table_s = " in proc.stdout
