"""A broken plugin breaks nothing else: an installed entry point of the
group drake_flex.kinds that is missing, raises at import, has a syntax
error, registers a kind that exists already or a badly named one is
named in one warning line and left out whole; --help, --list and a run
of the shipped kinds work (each of these was a traceback for every
command)."""

import os
from pathlib import Path
import subprocess
import sys

import pytest

ROOT = Path(__file__).resolve().parents[1]

PLUGINS = {
    "gone": None,  # an entry point whose module is not installed
    "raises": "raise RuntimeError('this plugin is broken')\n",
    "syntax": "def broken(:\n",
    "duplicate": (
        "from drake_flex import kinds\n"
        "kinds.register_plant(kinds.PlantKind(name='zz_ok', params=object,"
        " num_joints=1, make_plant=None, description='registered first'))\n"
        "kinds.register_law(kinds.LawKind(name='pd', config=object, "
        "make=None, description='a second pd'))\n"),
    "badname": (
        "from drake_flex import kinds\n"
        "kinds.register_law(kinds.LawKind(name='bad-name', config=object, "
        "make=None, description='not an identifier'))\n"),
}


@pytest.fixture(scope="module")
def broken_env(tmp_path_factory):
    site = tmp_path_factory.mktemp("site")
    info = site / "broken_kinds-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: "
                                   "broken-kinds\nVersion: 0.1\n")
    lines = ["[drake_flex.kinds]"]
    for name, source in PLUGINS.items():
        module = f"zz_plugin_{name}"
        lines.append(f"{name} = {module}")
        if source is not None:
            (site / f"{module}.py").write_text(source)
    (info / "entry_points.txt").write_text("\n".join(lines) + "\n")
    path = os.pathsep.join([str(site), os.environ.get("PYTHONPATH", "")])
    return dict(os.environ, PYTHONPATH=path, MPLBACKEND="Agg")


def _cli(args, env, cwd):
    return subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "run_diagram.py"), *args],
        capture_output=True, text=True, env=env, cwd=cwd, timeout=300)


@pytest.mark.parametrize("args", [["--help"], ["--list"],
                                  ["--duration", "0.2", "--no-plots"]])
def test_every_command_works_beside_broken_plugins(broken_env, tmp_path,
                                                   args):
    res = _cli([*args, "--out", str(tmp_path / "o")] if "--duration" in args
               else args, broken_env, tmp_path)
    assert res.returncode == 0, res.stderr[-800:]
    assert "Traceback" not in res.stderr
    warnings = [line for line in res.stderr.splitlines()
                if line.startswith("warning: the drake_flex.kinds plugin")]
    assert sorted(w.split("'")[1] for w in warnings) == sorted(PLUGINS)
    assert all(len(w) <= 240 for w in warnings)
    if args == ["--help"]:
        # the plugin that failed half-way is left out whole
        assert "zz_ok" not in res.stdout and "rigid2" in res.stdout
