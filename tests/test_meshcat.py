"""Meshcat: a saved recording (--html) renders in headless Chromium.

Needs Debian's chromium (``make test`` installs it where it may, as root
with apt) and a Meshcat server allowed by the network policy; skipped with
the reason otherwise.
"""

import shutil
import struct
import subprocess

import numpy as np
import pytest

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")


def _meshcat_or_skip():
    try:
        from drake_flex.systems.visualization import start_meshcat

        return start_meshcat()
    except Exception as err:  # DRAKE_ALLOW_NETWORK=none, no sockets
        pytest.skip(f"Meshcat cannot start here: {err}")


def _translation(meshcat, path: str) -> np.ndarray:
    """The translation Meshcat holds for ``path`` (its packed message ends
    with the 4x4 matrix, column-major, as 16 msgpack doubles)."""
    packed = meshcat._GetPackedTransform(path)[-16 * 9:]
    values = [struct.unpack(">d", packed[9 * i + 1: 9 * i + 9])[0]
              for i in range(16)]
    assert all(packed[9 * i] == 0xCB for i in range(16))
    return np.array(values[12:15])


@pytest.mark.parametrize("plant", ["rigid2", "flex2"])
def test_arm_visualizer_puts_segments_and_tip_where_the_model_says(plant):
    from drake_flex.diagram import make_plant
    from drake_flex.scenario import Scenario
    from drake_flex.systems.visualization import ArmVisualizer

    meshcat = _meshcat_or_skip()
    model = make_plant(Scenario.for_plant(plant, "pd")).model
    vis = ArmVisualizer(meshcat, model)
    ctx = vis.CreateDefaultContext()
    q = np.zeros(model.n_q)
    q[:2] = [0.4, -0.7]
    q[2:] = 0.01  # bent beam (flex2)
    vis.get_input_port(0).FixValue(ctx, np.concatenate([q, 0 * q]))
    vis.ForcedPublish(ctx)
    tip = model.forward_kinematics(q)
    np.testing.assert_allclose(_translation(meshcat, "drake_flex/tip"),
                               [tip[0], 0.0, tip[1]], atol=1e-12)
    points = model.link_points(q)
    for k, (i, j) in enumerate(vis.drawing.pairs):
        mid = 0.5 * (points[i] + points[j])
        np.testing.assert_allclose(
            _translation(meshcat, f"drake_flex/segment_{k}"),
            [mid[0], 0.0, mid[1]], atol=1e-12)
    assert len(vis.drawing.pairs) == (2 if plant == "rigid2" else 21)


@pytest.mark.skipif(CHROMIUM is None, reason="Debian's chromium is not "
                    "installed (make test installs it as root with apt)")
def test_saved_recording_renders_in_headless_chromium(cli, tmp_path):
    _meshcat_or_skip()
    html = tmp_path / "rec.html"
    res = cli("--plant", "flex2", "--ctrl", "pd", "--duration", "1",
              "--html", str(html), "--out", str(tmp_path / "out"),
              "--no-plots")
    assert res.returncode == 0, res.stderr
    import json

    # the run compiled; its recording was replayed from the logged states
    metrics = json.loads((tmp_path / "out" / "metrics.json").read_text())
    assert metrics["fast_path"] and metrics["backend"] != "python"
    assert "Python systems run" not in res.stderr
    # no live viewer was asked for, so no "listening for connections"
    assert "listening" not in res.stderr + res.stdout
    shot = tmp_path / "shot.png"
    # headless chromium now and then hangs on a loaded machine (seen once
    # in a clean-clone CI run, then 3 passes in 3 s each): a fresh
    # profile and another try, each bounded
    for attempt in range(3):
        try:
            subprocess.run([
                CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu",
                "--enable-unsafe-swiftshader", "--use-angle=swiftshader",
                "--disable-quic", "--no-first-run",
                "--disable-background-networking",
                "--disable-component-update", "--disable-sync",
                f"--user-data-dir={tmp_path / f'profile{attempt}'}",
                "--window-size=800,600", "--virtual-time-budget=5000",
                f"--screenshot={shot}", html.as_uri(),
            ], capture_output=True, timeout=60, check=False)
            break
        except subprocess.TimeoutExpired:
            continue
    assert shot.exists(), "chromium wrote no screenshot"
    import matplotlib.image

    img = matplotlib.image.imread(shot)[..., :3]
    assert img.std() > 0.02, "the page is blank"
    # the links are drawn in LINK_COLOR (0.2, 0.4, 0.8): bluish pixels
    r, g, b = img[..., 0], img[..., 1], img[..., 2]
    blue = (b > 0.55) & (b - r > 0.3) & (b - g > 0.15)
    assert blue.sum() > 50, f"no arm in the screenshot ({blue.sum()} px)"
    # framed on the arm: the camera sees the disc the arm can reach, so
    # the arm (about one radius long, whatever its pose) spans more than a
    # quarter of the 600 px view (Meshcat's default camera: about 90 px)
    rows, cols = np.nonzero(blue)
    span = max(rows.max() - rows.min(), cols.max() - cols.min())
    assert span > 150, f"the arm spans only {span} px of the view"
