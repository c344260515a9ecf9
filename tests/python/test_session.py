"""Sessions against a real mpmd: submit (path, JSON string, dict, embedded meshes), wait,
watch, stream frames (particles, attributes, meshes; from/to/stride; live), GetFrame,
pause/resume, cancel, delete."""

import json
import os
import threading
import time

import numpy as np
import pytest

import mpm_client
from conftest import MESH_DIR, box, long_scene, small_scene
from test_scene import CUBE_OBJ, mesh_object


def test_submit_dict_then_stream_every_frame(client, completed):
    s = client.session(completed)
    assert s.state == "COMPLETED" and s.state is mpm_client.SessionState.COMPLETED and s.done
    assert s.progress.frames_done == s.progress.frames_total == 7
    assert s.attributes == ["VELOCITY", "MATERIAL", "OBJECT"] and s.meshing
    assert [o.name for o in s.objects] == ["fluid_box", "jelly"]
    assert s.scene_name == "test" and s.owner == "anonymous" and s.error == ""
    assert s.create_time <= s.start_time <= s.end_time
    frames = list(s.frames(meshes=True))
    assert [f.index for f in frames] == list(range(7))
    n = s.particle_count
    assert n == sum(o.particles for o in s.objects) > 0
    for f in frames:
        assert f.time == pytest.approx(f.index / 120)
        assert f.positions.shape == (n, 3) and f.positions.dtype == np.float32
        assert f.velocities.shape == (n, 3) and f.velocities.dtype == np.float32
        assert f.material.shape == (n,) and f.material.dtype == np.uint16
        assert f.object.shape == (n,) and f.object.dtype == np.uint16
        assert np.bincount(f.object).tolist() == [o.particles for o in s.objects]
        assert f.object_names == ["fluid_box", "jelly"]
        assert set(f.meshes) == {"fluid_box", "jelly"}
        for m in f.meshes.values():
            assert m.vertices.dtype == np.float32 and m.vertices.shape[1] == 3 and len(m.vertices) > 0
            assert m.normals.shape == m.vertices.shape
            assert m.faces.dtype == np.uint32 and m.faces.max() < len(m.vertices)
    # Frame 0 is the initial state: the boxes where the scene put them; the jelly falls.
    jelly = frames[0].object == 1
    assert np.allclose(frames[0].positions[jelly].mean(axis=0), [0.7, 0.5, 0.5], atol=0.03)
    assert frames[-1].positions[jelly, 1].mean() < frames[0].positions[jelly, 1].mean()
    assert np.allclose(frames[0].velocities[jelly], [0, -1, 0])


def test_colliders_surfaces_stream_with_the_frames(client):
    scene = small_scene(frames=4, meshing=False, attributes=())
    scene["time"]["frame_duration"] = 0.01
    scene["colliders"] = [
        {"name": "pusher", "box": {"size": {"x": 0.1, "y": 0.1, "z": 0.1}},
         "transform": {"translation": {"x": 0.9, "y": 0.5, "z": 0.5}},
         "motion": {"velocity": {"x": -0.5}}},
        {"name": "floor", "plane": {"point": {"y": 0.1}, "normal": {"y": 1}}},
        {"name": "hidden", "sphere": {"radius": 0.05},
         "transform": {"translation": {"x": 0.5, "y": 0.9, "z": 0.5}}, "output_mesh": False},
    ]
    s = client.submit(scene)
    assert s.wait(timeout=60) == "COMPLETED", s.error
    assert [(c.name, c.shape, c.output_mesh) for c in s.colliders] == [
        ("pusher", "box", True), ("floor", "plane", True), ("hidden", "sphere", False)]
    frames = list(s.frames(colliders=True))
    assert [f.index for f in frames] == list(range(5))
    first = frames[0].colliders["pusher"]
    assert first.vertices.shape == (24, 3) and first.faces.shape == (12, 3)
    for f in frames:
        assert f.collider_names == ["pusher", "floor"] and list(f.colliders) == ["pusher", "floor"]
        assert f.meshes == {} and f.positions is not None
        box = f.colliders["pusher"]
        assert np.allclose(box.vertices, first.vertices + [-0.5 * f.time, 0, 0], atol=1e-6)
        assert np.array_equal(box.normals, first.normals) and np.array_equal(box.faces, first.faces)
        floor = f.colliders["floor"]
        assert floor.vertices.shape == (4, 3) and np.allclose(floor.vertices[:, 1], 0.1)
        assert np.allclose(floor.normals, [0, 1, 0])
    # Not asked for: none; one frame in one message: the same.
    assert next(s.frames()).colliders == {}
    one = s.frame(2, particles=False, colliders=True)
    assert one.positions is None and np.array_equal(one.colliders["pusher"].vertices,
                                                    frames[2].colliders["pusher"].vertices)


def test_frames_range_stride_and_content(client, completed):
    s = client.session(completed)
    full = {f.index: f for f in s.frames()}
    part = list(s.frames(from_frame=1, to_frame=5, stride=2, attributes=["OBJECT"]))
    assert [f.index for f in part] == [1, 3, 5]
    for f in part:
        assert f.velocities is None and f.material is None and f.meshes == {}
        assert np.array_equal(f.positions, full[f.index].positions)
        assert np.array_equal(f.object, full[f.index].object)
    only_meshes = next(s.frames(particles=False, meshes=True))
    assert only_meshes.positions is None and set(only_meshes.meshes) == {"fluid_box", "jelly"}
    # GetFrame: the same frame in one message.
    one = s.frame(4)
    assert one.index == 4 and np.array_equal(one.positions, full[4].positions)
    assert np.array_equal(one.velocities, full[4].velocities)
    # uint16 positions: within extent / 131070 of the float32 ones.
    q = next(s.frames(from_frame=4, to_frame=4, position_encoding="UINT16", attributes=[]))
    assert q.positions.dtype == np.float32
    assert np.abs(q.positions - full[4].positions).max() <= 1 / 131070 + 1e-7


def test_submit_path_and_json_string(client, tmp_path):
    scene = small_scene(frames=2, meshing=False, attributes=())
    path = tmp_path / "scene.json"
    path.write_text(json.dumps(scene))
    a = client.submit(str(path))
    b = client.submit(json.dumps(scene), labels={"kind": "json"})
    assert a.id != b.id
    assert a.wait(timeout=60) == "COMPLETED" and b.wait(timeout=60) == "COMPLETED"
    assert b.labels == {"kind": "json"}
    fa, fb = list(a.frames()), list(b.frames())
    assert len(fa) == len(fb) == 3
    for x, y in zip(fa, fb):  # same scene, same seed: the same particles bit for bit
        assert x.positions.tobytes() == y.positions.tobytes()
    assert b.id in [s.id for s in client.sessions(labels={"kind": "json"})]
    assert all(s.state == "COMPLETED" for s in client.sessions(states=["COMPLETED"]))


def test_embedded_meshes_reach_the_daemon(client, tmp_path):
    """The daemon has no --mesh-path: only embedded bytes can work."""
    (tmp_path / "cube.obj").write_text(CUBE_OBJ)
    objects = [mesh_object("cube.obj", "cube", scale=0.25)]
    spot = os.path.join(MESH_DIR, "spot.obj")
    if os.path.exists(spot):
        objects.append({"name": "spot", "material": "fluid", "mesh": {"path": os.path.abspath(spot)},
                        "transform": {"translation": {"x": 0.5, "y": 0.3, "z": 0.5}, "scale": 0.2},
                        "sampling": {"mode": "VERTICES"}})
    path = tmp_path / "mesh_scene.json"
    path.write_text(json.dumps(small_scene(frames=1, objects=objects, meshing=False)))
    s = client.submit(str(path))
    assert s.wait(timeout=60) == "COMPLETED", s.error
    counts = {o.name: o.particles for o in s.objects}
    # A 0.25 m cube at dx/2 spacing (dx = 1/24): about (0.25 * 48)^3 = 1728 particles.
    assert 1000 < counts["cube"] < 2500
    if "spot" in counts:
        with open(spot) as f:
            assert counts["spot"] == sum(1 for line in f if line.startswith("v "))
    f0 = next(s.frames())
    cube = f0.positions[f0.object == 0]
    assert np.all(np.abs(cube - 0.5) <= 0.125 + 1e-6)


def test_watch_reports_snapshot_progress_and_end(client):
    s = client.submit(small_scene(frames=3, meshing=False, attributes=()), start_paused=True)
    resumer = threading.Timer(0.3, s.resume)  # once the watch is open
    resumer.start()
    try:
        events = list(s.watch(timeout=60))
    finally:
        resumer.join()
    assert events[0].kind == "SNAPSHOT" and events[0].state == "PAUSED"
    assert "RUNNING" in [e.state for e in events if e.kind == "STATE_CHANGED"]
    assert events[-1].state == "COMPLETED" and events[-1].kind == "STATE_CHANGED"
    # The last frame's PROGRESS comes first; frames_done grows in PROGRESS events only.
    assert events[-2].kind == "PROGRESS" and events[-2].progress.frames_done == 4
    for before, e in zip(events, events[1:]):
        grew = e.progress.frames_done > before.progress.frames_done
        assert grew == (e.kind == "PROGRESS"), (before, e)
    done = [e.progress.frames_done for e in events]
    assert done == sorted(done) and done[-1] == 4
    assert s.state == "COMPLETED"  # watch updated the session
    assert s.wait(timeout=5) == "COMPLETED"  # returns at once when finished


def test_live_stream_follows_a_running_session(client):
    s = client.submit(small_scene(frames=8, meshing=False, attributes=("OBJECT",)), start_paused=True)
    assert s.state == "PAUSED"
    # The stream opens while the session is paused; it resumes half a second later.
    resumer = threading.Timer(0.5, s.resume)
    resumer.start()
    try:
        indices = [f.index for f in s.frames()]
    finally:
        resumer.join()
    assert indices == list(range(9))
    assert s.wait(timeout=30) == "COMPLETED"  # the last frame may come just before the state


def test_pause_resume_cancel_delete(client):
    s = client.submit(long_scene())
    deadline = time.monotonic() + 30
    while s.refresh().progress.frames_done < 2 and time.monotonic() < deadline:
        time.sleep(0.05)
    assert s.state == "RUNNING"
    assert s.pause().state == "PAUSED"
    done = s.refresh().progress.frames_done
    time.sleep(0.3)
    assert s.refresh().progress.frames_done == done and s.state == "PAUSED"
    assert s.resume().state in ("RUNNING", "QUEUED")
    while s.refresh().progress.frames_done <= done and time.monotonic() < deadline:
        time.sleep(0.05)
    assert s.progress.frames_done > done
    with pytest.raises(mpm_client.DeadlineExceeded):
        s.wait(timeout=0.2)
    with pytest.raises(TimeoutError):
        s.wait(timeout=0.2)
    assert s.cancel().state == "CANCELLED" or s.refresh().state == "CANCELLED"
    assert s.wait(timeout=10) == "CANCELLED"
    # Frames stay readable after a cancel; an open-ended stream ends at the last one.
    kept = list(s.frames(attributes=[]))
    assert kept and [f.index for f in kept] == list(range(len(kept)))
    with pytest.raises(mpm_client.FailedPrecondition):
        s.pause()
    s.delete()
    with pytest.raises(mpm_client.NotFound):
        s.refresh()
    with pytest.raises(mpm_client.NotFound):
        s.delete()


def test_stopping_iteration_early_cancels_the_stream(client, completed):
    s = client.session(completed)
    it = s.frames()
    assert next(it).index == 0
    it.close()  # the call is cancelled; the next stream works as usual
    assert [f.index for f in s.frames(from_frame=5)] == [5, 6]


def test_objects_name_the_new_material_models(client):
    scene = small_scene(frames=2, meshing=False, attributes=("MATERIAL",), objects=[
        box("pile", "sand", size=0.2, at=(0.3, 0.3, 0.5)),
        box("lump", "clay", size=0.2, at=(0.7, 0.3, 0.5)),
        box("ball", "neo_hookean", size=0.2, at=(0.3, 0.7, 0.5)),
        box("drop", "honey", size=0.2, at=(0.7, 0.7, 0.5))])
    scene["materials"] = [{"name": "honey", "fluid": {"viscosity": 0.05}},
                          {"name": "clay", "plasticine": {"yield_stress": 50, "hardening": 10}}]
    s = client.submit(scene)
    s.wait()
    assert s.state == "COMPLETED", s.error
    assert [(o.name, o.material, o.material_model) for o in s.objects] == [
        ("pile", "sand", "sand"), ("lump", "clay", "plasticine"),
        ("ball", "neo_hookean", "neo_hookean"), ("drop", "honey", "fluid")]
    last = list(s.frames())[-1]
    assert np.bincount(last.material).tolist() == [o.particles for o in s.objects]
