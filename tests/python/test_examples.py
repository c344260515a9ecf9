"""The examples run against the test daemon: quickstart prints per-object statistics,
plot_frames writes PNGs, blender_import loads an mpmctl mesh export and blender_render renders
frames of it (both skipped without blender)."""

import json
import os
import re
import shutil
import subprocess
import sys

import pytest

from conftest import EXAMPLES, REPO, run_mpmctl, small_scene

PNG = b"\x89PNG\r\n\x1a\n"


def example_env():
    env = dict(os.environ)
    env["PYTHONPATH"] = os.path.join(REPO, "client", "python")
    env.pop("MPM_TOKEN", None)
    return env


@pytest.fixture(scope="module")
def scene_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("examples") / "small.json"
    path.write_text(json.dumps(small_scene(frames=5)))
    return path


def test_quickstart(daemon, scene_file):
    r = subprocess.run([sys.executable, os.path.join(EXAMPLES, "quickstart.py"), str(scene_file),
                        "--server", daemon.address], capture_output=True, text=True, timeout=60,
                       env=example_env())
    assert r.returncode == 0, r.stderr
    lines = [l for l in r.stdout.splitlines() if l.startswith("frame")]
    assert len(lines) == 6 * 2  # 6 frames x 2 objects
    first = re.match(r"frame +0 .* jelly +(\d+) particles +centroid \(([\d.]+), ([\d.]+), ([\d.]+)\)", lines[1])
    assert first and int(first.group(1)) > 0
    assert abs(float(first.group(2)) - 0.7) < 0.03 and abs(float(first.group(3)) - 0.5) < 0.03
    assert r.stdout.rstrip().endswith("COMPLETED")


def test_plot_frames(daemon, scene_file, tmp_path):
    out = tmp_path / "plots"
    r = subprocess.run([sys.executable, os.path.join(EXAMPLES, "plot_frames.py"), str(scene_file),
                        "--server", daemon.address, "--out", str(out), "--every", "2"],
                       capture_output=True, text=True, timeout=120, env=example_env())
    assert r.returncode == 0, r.stderr
    names = sorted(os.listdir(out))
    assert names == ["frame_0000.png", "frame_0002.png", "frame_0004.png", "heights.png"]
    for name in names:
        data = (out / name).read_bytes()
        assert data.startswith(PNG) and len(data) > 10_000


def blender_and_export(daemon, client, tmp_path):
    """The blender binary (skips without it) and an mpmctl mesh export of a 3-frame session."""
    blender = shutil.which("blender")
    if blender is None:
        pytest.skip("blender is not installed (apt-get install --no-install-recommends blender)")
    s = client.submit(small_scene(frames=3))
    assert s.wait(timeout=60) == "COMPLETED"
    out = tmp_path / "export"
    r = run_mpmctl("--server", daemon.address, "frames", s.id, "--out", str(out), "--meshes")
    assert r.returncode == 0, r.stderr
    return blender, out


def test_blender_import(daemon, client, tmp_path):
    blender, out = blender_and_export(daemon, client, tmp_path)
    png, blend = tmp_path / "render.png", tmp_path / "seq.blend"
    r = subprocess.run([blender, "-b", "--factory-startup", "--python-exit-code", "1", "--python",
                        os.path.join(EXAMPLES, "blender_import.py"), "--", str(out), "--render", "2",
                        "--output", str(png), "--samples", "4", "--resolution", "160", "120",
                        "--save", str(blend)], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    assert "blender_import: 8 meshes of 2 objects, frames 0..3" in r.stdout
    assert png.read_bytes().startswith(PNG)
    # In the saved file, frame 2 shows exactly the two frame-2 meshes.
    expr = ("import bpy; s = bpy.context.scene; s.frame_set(2); "
            "print('VISIBLE', sorted(o.name for o in s.objects if o.type == 'MESH' and not o.hide_render))")
    r = subprocess.run([blender, "-b", str(blend), "--python-exit-code", "1", "--python-expr", expr],
                       capture_output=True, text=True, timeout=60)
    assert "VISIBLE ['fluid_box_0002', 'jelly_0002']" in r.stdout, r.stdout[-2000:]


def test_blender_render(daemon, client, tmp_path):
    blender, out = blender_and_export(daemon, client, tmp_path)
    pngs = tmp_path / "pngs"
    r = subprocess.run([os.path.join(REPO, "scripts", "render.sh"), str(out), "1", "3",
                        "--png-dir", str(pngs), "--prefix", "small-", "--samples", "4",
                        "--resolution", "160", "90"],
                       capture_output=True, text=True, timeout=180, env=dict(os.environ, BLENDER=blender))
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    assert "blender_render: 4 meshes of 2 objects for frames 1 3" in r.stdout
    assert sorted(os.listdir(pngs)) == ["small-0001.png", "small-0003.png"]
    for name in os.listdir(pngs):
        assert (pngs / name).read_bytes().startswith(PNG)
    r = subprocess.run([os.path.join(REPO, "scripts", "render.sh"), str(out), "9",
                        "--png-dir", str(pngs)], capture_output=True, text=True, timeout=120,
                       env=dict(os.environ, BLENDER=blender))
    assert r.returncode != 0 and "no OBJ meshes for frame(s) 9" in r.stdout + r.stderr
