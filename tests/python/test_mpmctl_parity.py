"""The client's frames are the frames `mpmctl frames` writes: positions and attributes bit for
bit, write_ply byte for byte, meshes vertex for vertex; `mpmctl submit` sessions read here."""

import json
import os

import numpy as np

import mpm_client
from conftest import run_mpmctl, small_scene


def test_frames_equal_mpmctl_files(client, daemon, completed, tmp_path):
    out = tmp_path / "mpmctl"
    r = run_mpmctl("--server", daemon.address, "frames", completed, "--out", str(out),
                   "--particles", "--meshes")
    assert r.returncode == 0, r.stderr
    manifest = json.loads((out / "manifest.json").read_text())
    s = client.session(completed)
    frames = list(s.frames(meshes=True))
    assert [f["index"] for f in manifest["frames"]] == [f.index for f in frames]
    assert [o["name"] for o in manifest["objects"]] == s.object_names
    assert manifest["frame_count"] == s.progress.frames_total
    for f, entry in zip(frames, manifest["frames"]):
        assert entry["time"] == f.time
        ply = out / mpm_client.particles_file_name(f.index, manifest["frame_count"])
        theirs = mpm_client.read_ply(ply)
        for name in ("positions", "velocities", "material", "object"):
            a, b = getattr(f, name), getattr(theirs, name)
            assert a.dtype == b.dtype and a.tobytes() == b.tobytes(), (f.index, name)
        mine = tmp_path / "mine.ply"
        f.write_ply(mine)
        assert mine.read_bytes() == ply.read_bytes(), f.index
        for name, mesh in f.meshes.items():
            obj = mpm_client.read_obj(out / mpm_client.frame_file_name(f.index, manifest["frame_count"], name, "obj"))
            # assimp renumbers vertices by first use; the same float32 values, triangle by triangle.
            assert len(obj.faces) == len(mesh.faces)
            assert np.array_equal(obj.vertices[obj.faces], mesh.vertices[mesh.faces]), (f.index, name)


def test_mpmctl_submitted_session_streams_here(client, daemon, tmp_path):
    scene = tmp_path / "s.json"
    scene.write_text(json.dumps(small_scene(frames=2, meshing=False, attributes=("OBJECT",))))
    out = tmp_path / "out"
    r = run_mpmctl("--server", daemon.address, "--json", "submit", str(scene), "--out", str(out))
    assert r.returncode == 0, r.stderr
    session_id = json.loads(r.stdout.splitlines()[0])["id"]
    s = client.session(session_id)
    assert s.state == "COMPLETED" and s.attributes == ["OBJECT"]
    for f in s.frames():
        assert (out / mpm_client.particles_file_name(f.index, 3)).read_bytes() == \
            mpm_client.encode_ply(f.positions, object=f.object)
    assert sorted(os.listdir(out)) == ["frame_0000_particles.ply", "frame_0001_particles.ply",
                                       "frame_0002_particles.ply", "manifest.json"]
