"""No module needs an optional extra at import time; solvers that need one say which (``.ci/import_all.py``)."""

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_every_module_imports_with_the_optional_extras_hidden(tmp_path):
    p = subprocess.run([sys.executable, str(ROOT / ".ci" / "import_all.py")], capture_output=True, text=True,
                       cwd=tmp_path, timeout=300)
    assert p.returncode == 0, p.stderr[-3000:]
    assert "modules imported" in p.stdout and "ilp-scip (needs the Python package 'pyscipopt'" in p.stdout
