"""load_scene: paths, JSON strings, dicts; meshes embedded as bytes with the search order of
server/scene/mesh_resolver.h (scene folder, mesh_path, $MPM_MESH_PATH,
<scene>/../../shared/meshes)."""

import json
import os

import pytest

import mpm_client
from conftest import MESH_DIR, REPO, run_mpmctl, small_scene

CUBE_OBJ = """# unit cube
v -0.5 -0.5 -0.5
v 0.5 -0.5 -0.5
v 0.5 0.5 -0.5
v -0.5 0.5 -0.5
v -0.5 -0.5 0.5
v 0.5 -0.5 0.5
v 0.5 0.5 0.5
v -0.5 0.5 0.5
f 1 3 2
f 1 4 3
f 5 6 7
f 5 7 8
f 1 2 6
f 1 6 5
f 4 7 3
f 4 8 7
f 1 5 8
f 1 8 4
f 2 3 7
f 2 7 6
"""


def mesh_object(path, name="cube", scale=0.2):
    return {"name": name, "material": "elastic", "mesh": {"path": path},
            "transform": {"translation": {"x": 0.5, "y": 0.5, "z": 0.5}, "scale": scale}}


def test_json_file_string_and_dict_give_the_same_scene(tmp_path):
    scene = small_scene()
    path = tmp_path / "s.json"
    path.write_text(json.dumps(scene))
    from_file = mpm_client.load_scene(str(path))
    assert from_file == mpm_client.load_scene(json.dumps(scene))
    assert from_file == mpm_client.load_scene(scene)
    assert from_file == mpm_client.load_scene(path)  # os.PathLike
    assert from_file.time.frames == 6 and len(from_file.objects) == 2


def test_relative_mesh_beside_the_scene_file_is_embedded(tmp_path):
    (tmp_path / "meshes").mkdir()
    (tmp_path / "meshes" / "Cube.OBJ").write_text(CUBE_OBJ)
    path = tmp_path / "s.json"
    path.write_text(json.dumps(small_scene(objects=[mesh_object("meshes/Cube.OBJ")])))
    scene = mpm_client.load_scene(str(path))
    mesh = scene.objects[0].mesh
    assert mesh.path == "" and mesh.format == "obj" and mesh.data == CUBE_OBJ.encode()


def test_absolute_mesh_path_is_embedded():
    spot = os.path.join(MESH_DIR, "spot.obj")
    if not os.path.exists(spot):
        pytest.skip("no seed meshes in " + MESH_DIR)
    scene = mpm_client.load_scene(small_scene(objects=[mesh_object(os.path.abspath(spot), "spot")]))
    with open(spot, "rb") as f:
        assert scene.objects[0].mesh.data == f.read()
    assert scene.objects[0].mesh.format == "obj"


def test_mesh_path_env_and_mesh_path_argument(tmp_path, monkeypatch):
    a, b = tmp_path / "a", tmp_path / "b"
    a.mkdir()
    b.mkdir()
    (a / "m.obj").write_text(CUBE_OBJ)
    (b / "m.obj").write_text(CUBE_OBJ.replace("unit cube", "other"))
    scene = small_scene(objects=[mesh_object("m.obj")])
    monkeypatch.setenv("MPM_MESH_PATH", "%s:%s" % (b, a))
    monkeypatch.chdir(tmp_path)
    assert b"other" in mpm_client.load_scene(scene).objects[0].mesh.data
    # mesh_path comes before $MPM_MESH_PATH
    assert b"unit cube" in mpm_client.load_scene(scene, mesh_path=[str(a)]).objects[0].mesh.data


def test_seed_meshes_found_from_the_scene_folder():
    """scenes/seed.json names bunny.obj etc.; they are in <scenes>/../../shared/meshes."""
    if not os.path.isdir(MESH_DIR):
        pytest.skip("no seed meshes")
    scene = mpm_client.load_scene(os.path.join(REPO, "scenes", "seed.json"))
    assert all(o.mesh.data and o.mesh.format == "obj" and not o.mesh.path for o in scene.objects)


def test_missing_mesh_names_the_field(tmp_path):
    with pytest.raises(mpm_client.NotFound) as e:
        mpm_client.load_scene(small_scene(objects=[box_ok(), mesh_object("nope.obj")]), scene_dir=str(tmp_path))
    assert e.value.details.startswith("objects[1].mesh.path: \"nope.obj\" not found")
    assert e.value.code.name == "NOT_FOUND"


def box_ok():
    return small_scene()["objects"][0]


def test_bad_scene_text_is_invalid_argument(tmp_path):
    with pytest.raises(mpm_client.InvalidArgument) as e:
        mpm_client.load_scene('{"domain": {"resolutoin": 8}}')
    assert "resolutoin" in e.value.details
    with pytest.raises(mpm_client.InvalidArgument):
        mpm_client.load_scene({"objects": "not a list"})
    with pytest.raises(mpm_client.NotFound):
        mpm_client.load_scene(str(tmp_path / "missing.json"))
    with pytest.raises(TypeError):
        mpm_client.load_scene(42)


def enum_scene():
    """small_scene() with enum values outside their enums, as JSON numbers (proto3 keeps them)."""
    scene = small_scene(meshing=False)
    scene["domain"]["walls"] = {"behavior": 7}
    scene["domain"]["faces"] = {"y_min": {"behavior": "SLIP"}, "z_max": {"behavior": 12}}
    scene["objects"][1]["sampling"] = {"mode": 5}
    scene["output"]["attributes"] = ["VELOCITY", 99]
    return scene


def test_check_enums_names_every_field_like_mpmctl():
    assert mpm_client.load_scene(enum_scene()).domain.walls.behavior == 7  # kept as an int
    with pytest.raises(ValueError) as e:
        mpm_client.check_enums(mpm_client.load_scene(enum_scene()))
    assert isinstance(e.value, mpm_client.InvalidArgument)
    # The lines of server/scene/scene_validation.cc's ValidateSceneEnums, in its order.
    assert e.value.details == ("domain.walls.behavior: 7 is not a known WallBehavior\n"
                               "domain.faces.z_max.behavior: 12 is not a known WallBehavior\n"
                               "objects[1].sampling.mode: 5 is not a known Mode\n"
                               "output.attributes[1]: 99 is not a known Attribute")
    mpm_client.check_enums(mpm_client.load_scene(small_scene()))  # known values: no error


def test_submit_refuses_unknown_enum_values_before_sending(tmp_path):
    scene = tmp_path / "enum.json"
    scene.write_text(json.dumps(enum_scene()))
    # Nobody listens on port 1: the refusal comes before any connection is tried, as mpmctl's.
    with mpm_client.Client("127.0.0.1:1", token="", timeout=3) as client:
        with pytest.raises(mpm_client.InvalidArgument) as e:
            client.submit(str(scene))
    r = run_mpmctl("--server", "127.0.0.1:1", "--timeout", "3", "submit", str(scene))
    assert r.returncode == 1
    assert r.stderr == "mpmctl submit: %s: %s\n" % (scene, e.value.details.replace("\n", ";"))
