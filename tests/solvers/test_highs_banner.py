"""HiGHS's banner must not reach stdout (it goes to stderr), whether stdout is a pipe or a file."""

import subprocess
import sys

import pytest

CODE = """
from rsbench.solvers._highs import new_highs
h = new_highs()
h2 = new_highs()
print("ours")
"""


@pytest.mark.parametrize("to_file", [False, True])
def test_banner_goes_to_stderr(tmp_path, to_file):
    if to_file:
        out = tmp_path / "out.txt"
        with open(out, "w") as f:
            p = subprocess.run([sys.executable, "-c", CODE], stdout=f, stderr=subprocess.PIPE, text=True, check=True)
        stdout = out.read_text()
    else:
        p = subprocess.run([sys.executable, "-c", CODE], capture_output=True, text=True, check=True)
        stdout = p.stdout
    assert stdout == "ours\n"
    if _prints_a_banner():  # highspy 1.16.0 prints one; 1.16.1 prints none
        assert "Running HiGHS" in p.stderr


def _prints_a_banner() -> bool:
    """Whether this highspy prints its banner at all (a plain ``Highs()`` in a fresh process)."""
    raw = subprocess.run([sys.executable, "-c", "import highspy; highspy.Highs()"], capture_output=True, text=True,
                         check=True)
    return "Running HiGHS" in raw.stdout + raw.stderr
