"""Input that used to end in a traceback, now one line: YAML nested
thousands of levels deep (a scenario, a sweep), a sweep file with a
Python tag (never run), LQR weights Drake's Riccati solver cannot take,
an ``--out`` that is a symbolic link to nothing, and a huge sparse file
as a scenario or sweep (refused before it is read)."""

from conftest import run_cli
import pytest

from drake_flex.app.sweep_jobs import load_sweep
from drake_flex.diagram import build_diagram
from drake_flex.scenario import load_scenario
from drake_flex.scenario.catalog import load_named
from drake_flex.scenario.overrides import apply

DEEP = 3000


@pytest.mark.parametrize("nested", ["[" * DEEP + "]" * DEEP,
                                    "{a: " * DEEP + "1" + "}" * DEEP])
def test_a_scenario_nested_thousands_deep_is_one_line(nested):
    with pytest.raises(ValueError, match="nested deeper") as err:
        load_scenario(data=f"plant: rigid2\nextra: {nested}\n")
    assert "\n" not in str(err.value) and len(str(err.value)) < 200


def test_a_sweep_nested_thousands_deep_is_one_line(tmp_path):
    sweep = tmp_path / "deep.yaml"
    sweep.write_text("base: main\ngrid:\n  K1: " + "[" * DEEP + "]" * DEEP)
    with pytest.raises(ValueError, match="nested deeper"):
        load_sweep(sweep)


@pytest.mark.parametrize("where", ["K1: {tag}", "K1: [{tag}]"])
def test_a_sweep_with_a_python_tag_is_one_line_and_never_runs(tmp_path,
                                                              where):
    marker = tmp_path / "ran"
    tag = f'!!python/object/apply:os.system ["touch {marker}"]'
    sweep = tmp_path / "tagged.yaml"
    sweep.write_text("base: main\ngrid:\n  " + where.format(tag=tag) + "\n")
    with pytest.raises(ValueError, match="not valid YAML") as err:
        load_sweep(sweep)
    assert "\n" not in str(err.value)
    assert not marker.exists()


@pytest.mark.parametrize("plant, key, value", [
    ("flex1", "lqr.q_deflection", 1e308), ("rigid2", "lqr.q_joint", 1e300)])
def test_lqr_weights_the_riccati_solver_cannot_take_are_one_line(
        plant, key, value):
    scenario = apply(load_named("flex1_lqr"), {"plant": plant, key: value})
    with pytest.raises(ValueError, match="lqr: no regulator at these "
                       "weights") as err:
        build_diagram(scenario)
    assert "\n" not in str(err.value) and len(str(err.value)) <= 200


def test_an_out_that_links_to_nothing_is_one_line(tmp_path):
    link = tmp_path / "out"
    link.symlink_to(tmp_path / "nowhere" / "x")
    res = run_cli("--plant", "rigid2", "--set", "duration=0.1", "--out",
                  str(link))
    lines = res.stderr.strip().splitlines()
    assert res.returncode == 2 and len(lines) == 1, res.stderr[-400:]
    assert "a symbolic link to nothing" in lines[0]
    assert link.is_symlink() and not (tmp_path / "nowhere").exists()


@pytest.mark.parametrize("what", ["scenario", "sweep"])
def test_a_huge_sparse_file_is_refused_before_it_is_read(tmp_path,
                                                        monkeypatch, what):
    """A 10 GB sparse file as a scenario or a sweep (reading it took 43 s
    and 10 GB of memory before the size was checked): one line, and the
    file is never opened."""
    import builtins

    from drake_flex.scenario import yaml_text

    huge = tmp_path / "huge.yaml"
    with open(huge, "wb") as f:
        f.truncate(10 * 2**30)
    opened = []
    real_open = builtins.open

    def watched(file, *args, **kwargs):
        if str(file) == str(huge):
            opened.append(file)
        return real_open(file, *args, **kwargs)

    monkeypatch.setattr(yaml_text, "open", watched, raising=False)
    monkeypatch.setattr(builtins, "open", watched)
    load = (lambda: load_scenario(filename=str(huge))) if what == \
        "scenario" else (lambda: load_sweep(huge))
    with pytest.raises(ValueError, match="kB of YAML is more than the 256") \
            as err:
        load()
    assert "\n" not in str(err.value) and not opened
