"""The README's Python example runs as written, and so does every command
in its shell blocks, except those listed as needing Docker (or being the
test suite itself)."""

import os
from pathlib import Path
import re
import shlex
import subprocess
import sys

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()

# commands that cannot run here, and why
NOT_RUN = {
    "make test": "the test suite itself",
    "docker": "needs a Docker engine",
    # its one study is tests/test_validation.py's, which writes the
    # report as the command does and checks it against docs/
    "python scripts/validation_report.py": "runs in tests/test_validation.py",
}


def shell_commands(text: str) -> list[str]:
    """Each command of the ```sh blocks: continuation lines joined,
    comments dropped."""
    commands = []
    for block in re.findall(r"```sh\n(.*?)```", text, flags=re.S):
        for line in block.replace("\\\n", " ").splitlines():
            line = line.split("  #")[0].strip()
            if line:
                commands.append(line)
    return commands


def not_run(command: str) -> str | None:
    for prefix, why in NOT_RUN.items():
        if command.startswith(prefix) or f" {prefix} " in f" {command} ":
            return why
    return None


COMMANDS = shell_commands(README)


def test_readme_lists_its_commands():
    assert "python scripts/run_diagram.py --plant flex2 --ctrl dynamic" \
        in COMMANDS
    assert any(c.startswith("docker") for c in COMMANDS)
    assert len(COMMANDS) >= 10


def test_readme_example_runs():
    blocks = re.findall(r"```python\n(.*?)```", README, flags=re.S)
    assert blocks, "README has no python example"
    for block in blocks:
        exec(compile(block, "README.md", "exec"), {})


@pytest.fixture
def checkout(tmp_path: Path) -> Path:
    """A folder in which the README's relative paths work and whose
    results/ is the test's own."""
    for name in ("scripts", "diagrams", "Makefile", "pyproject.toml",
                 ".venv"):
        if (ROOT / name).exists():
            (tmp_path / name).symlink_to(ROOT / name)
    return tmp_path


@pytest.mark.parametrize("command", COMMANDS)
def test_readme_command_runs(command: str, checkout: Path):
    why = not_run(command)
    if why is not None:
        pytest.skip(f"{command!r} {why}")
    argv = shlex.split(command)
    if argv[0] == "python":
        argv[0] = sys.executable
    elif argv[0] == "make" and not (ROOT / ".venv" / "bin" / "python").exists():
        pytest.skip("make targets need the checkout's .venv (make test)")
    env = dict(os.environ, MPLBACKEND="Agg")
    if argv[0] == "make":
        # the installed package counts as current (make's -o): a
        # pyproject.toml newer than the install stamp would make `make
        # run` reinstall the package under the other tests running beside
        # this one (tests/test_install.py installs a clean clone)
        argv[1:1] = ["-o", ".venv/.installed"]
    done = subprocess.run(argv, cwd=checkout, env=env, capture_output=True,
                          text=True, timeout=600)
    assert done.returncode == 0, (command, done.stderr[-2000:])
