"""The Docker image's steps, replayed without a Docker engine (none runs
on our machines): a fresh Python 3.12 virtual environment, ``pip install .``
(not editable) from a clean clone, then the image's default command run
from a folder outside the checkout. A forgotten package-data file or entry
point fails here, not on a user's machine.

Skipped, with the reason, where no Python 3.12 or no git is found.
"""

import glob
import json
import os
from pathlib import Path
import re
import shutil
import subprocess

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _python312() -> str | None:
    """A working Python 3.12: pyenv's installs first (its shims fail when
    3.12 is not the selected version), then PATH."""
    root = os.environ.get("PYENV_ROOT", os.path.expanduser("~/.pyenv"))
    candidates = sorted(glob.glob(f"{root}/versions/3.12*/bin/python3.12"),
                        reverse=True)
    candidates += [p for p in [shutil.which("python3.12")] if p]
    for candidate in candidates:
        ok = subprocess.run([candidate, "-c", "import venv"],
                            capture_output=True, timeout=60)
        if ok.returncode == 0:
            return candidate
    return None


def _dockerfile_cmd() -> list[str]:
    """The Dockerfile's CMD (exec form), as a list."""
    text = (ROOT / "Dockerfile").read_text()
    match = re.search(r"^CMD\s+(\[.*\])\s*$", text, re.M)
    assert match, "the Dockerfile has no exec-form CMD"
    return json.loads(match.group(1))


def test_dockerfile_follows_the_contract():
    text = (ROOT / "Dockerfile").read_text()
    assert re.search(r"^FROM python:3\.12-slim-bookworm\s*$", text, re.M)
    for lib in ("libglib2.0-0", "libx11-6", "libsm6", "graphviz", "gcc",
                "libc6-dev"):
        assert lib in text
    assert re.search(r"^USER (?!root)\w+", text, re.M)
    assert "MPLBACKEND=Agg" in text and "EXPOSE 7000-7099" in text
    assert re.search(r"^RUN pip install (?!-e)", text, re.M)
    cmd = _dockerfile_cmd()
    assert cmd[:5] == ["drake-flex", "--plant", "flex2", "--ctrl",
                       "dynamic"] and cmd[-2:] == ["--out", "/out"]
    ignored = (ROOT / ".dockerignore").read_text().split()
    assert {".venv", "results", "**/__pycache__"} <= set(ignored)


@pytest.mark.skipif(_python312() is None, reason="no Python 3.12 found "
                    "(PATH or pyenv)")
@pytest.mark.skipif(shutil.which("git") is None, reason="git not found")
def test_clean_clone_installs_and_runs_outside_the_checkout(tmp_path):
    python = _python312()
    src, venv, elsewhere = (tmp_path / "src", tmp_path / "venv",
                            tmp_path / "elsewhere")
    subprocess.run(["git", "clone", "--quiet", "--no-local", str(ROOT),
                    str(src)], check=True, timeout=120)
    subprocess.run([python, "-m", "venv", str(venv)], check=True,
                   timeout=120)
    pip = subprocess.run(
        [str(venv / "bin/python"), "-m", "pip", "install", "--quiet",
         str(src)], capture_output=True, text=True, timeout=900)
    assert pip.returncode == 0, pip.stderr[-2000:]
    shutil.rmtree(src)  # nothing may depend on the checkout any more
    elsewhere.mkdir()
    env = {k: v for k, v in os.environ.items()
           if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    env.update(MPLBACKEND="Agg", PATH=f"{venv / 'bin'}:{env['PATH']}")

    def run(*args, timeout=600):
        return subprocess.run(list(args), capture_output=True, text=True,
                              cwd=elsewhere, env=env, timeout=timeout)

    listed = run("drake-flex", "--list")
    assert listed.returncode == 0, listed.stderr
    assert "table4-4" in listed.stdout
    out = elsewhere / "out"
    cmd = [out.as_posix() if a == "/out" else a for a in _dockerfile_cmd()]
    res = run(*cmd)
    assert res.returncode == 0, res.stderr[-2000:]
    m = json.loads((out / "metrics.json").read_text())
    assert m["plant"] == "flex2" and m["ctrl"] == "dynamic" and m["stable"]
    # auto's pick (casadi: the main loop is stiff and clean), no fallback
    assert "fast_path_fallback" not in m, m["fast_path_fallback"]
    assert m["backend_choice"].startswith(m["backend"] + ": ")
    assert (out / "summary.png").exists()
    # a shipped scenario by name, with the installed package only
    res = run("drake-flex", "--scenario", "table3-1", "--duration", "1",
              "--out", str(elsewhere / "t31"), "--no-plots")
    assert res.returncode == 0, res.stderr[-2000:]
    # the native fast path builds against the installed Python 3.12
    m = json.loads((elsewhere / "t31" / "metrics.json").read_text())
    assert m["backend"] == "native", m.get("fast_path_fallback")
    version = run("python", "-c", "import sys, drake_flex; "
                  "print(sys.version_info[:2], drake_flex.__file__)")
    assert "(3, 12)" in version.stdout
    assert str(venv) in version.stdout
