"""The .pyi stubs of python/vita/ are the built module's signatures (python/tools/stubgen.py)."""
import os
import pathlib
import subprocess
import sys

import vita

ROOT = pathlib.Path(__file__).resolve().parents[2]


def test_the_committed_stubs_match_the_built_module():
    env = dict(os.environ, PYTHONPATH=str(pathlib.Path(vita.__file__).parents[1]))
    result = subprocess.run([sys.executable, str(ROOT / "python" / "tools" / "stubgen.py"), "--check"], env=env,
                            capture_output=True, text=True)
    assert result.returncode == 0, result.stderr


def test_help_shows_the_equation_and_the_parameters():
    doc = vita.loss.pdt.__doc__ + vita.loss.pdt.__init__.__doc__
    assert "w^{f}_k" in doc and "tversky_eps: float = 1e-06" in doc
    assert "T = fuse" in vita.postprocess.__doc__ or "\\mathbf{T}" in vita.postprocess.__doc__
