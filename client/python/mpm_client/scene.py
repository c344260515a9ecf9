"""Scenes for a remote daemon: parsed into mpm.v1.Scene with every mesh file embedded.

A scene is given as a path to a JSON file, a JSON string, a dict (protobuf's JSON mapping of
mpm.v1.Scene, proto/mpm/v1/scene.proto) or an mpm.v1.Scene message. Each object whose shape is
`mesh.path` gets the file's bytes in `mesh.data`, its extension (lower case, no dot) in
`mesh.format`, and `path` cleared, so the daemon needs no files (as `mpmctl submit` does,
client/cli/scene_embed.cc).

A relative mesh path is looked up, in order, in the scene file's folder (the working directory
for a JSON string or dict unless scene_dir is given), each folder of `mesh_path`, each folder of
$MPM_MESH_PATH (colon-separated), <scene_dir>/../../shared/meshes and ../shared/meshes (from the
working directory). This mirrors the C++ resolver, server/scene/mesh_resolver.cc
(DefaultMeshPath, ResolveMeshPath), in Python: both run the cases of
tests/scene/mesh_resolver_cases.txt (tests/python/test_mesh_resolver.py and
tests/scene/mesh_resolver_test.cc), so change them together.
"""

import json
import os

from google.protobuf import json_format

from . import errors
from ._stubs import scene_pb2


def _mesh_search_path(scene_dir, mesh_path):
    dirs = list(mesh_path or [])
    env = os.environ.get("MPM_MESH_PATH")
    if env:
        dirs += [d for d in env.split(":") if d]
    for d in (os.path.join(scene_dir or ".", "..", "..", "shared", "meshes"),
              os.path.join("..", "shared", "meshes")):
        if os.path.isdir(d):
            dirs.append(os.path.realpath(d))
    return dirs


def resolve_mesh_path(path, scene_dir=None, mesh_path=None):
    """The file a scene's mesh path names (see the module's search order).

    Raises NotFound naming every place looked in.
    """
    if os.path.isabs(path):
        if not os.path.exists(path):
            raise errors.NotFound('"%s" does not exist' % path)
        return path
    tried = []
    for d in [scene_dir or "."] + _mesh_search_path(scene_dir, mesh_path):
        candidate = os.path.join(d, path)
        if os.path.isfile(candidate):
            return candidate
        tried.append(candidate)
    raise errors.NotFound('"%s" not found (looked in %s; add folders with mesh_path or MPM_MESH_PATH)'
                          % (path, ", ".join(tried)))


def _parse(text, source):
    scene = scene_pb2.Scene()
    try:
        json_format.Parse(text, scene, ignore_unknown_fields=False)
    except json_format.ParseError as e:
        raise errors.InvalidArgument("%s: not a valid mpm.v1.Scene: %s" % (source, e)) from None
    return scene


def load_scene(scene, mesh_path=None, scene_dir=None):
    """Returns the mpm.v1.Scene for `scene` (path, JSON string, dict or Scene) with meshes embedded.

    mesh_path: extra folders searched for relative mesh paths (like mpmctl's --mesh-path).
    scene_dir: the folder relative paths start from for a JSON string, dict or message
    (default: the working directory; for a file: the file's folder).
    Raises InvalidArgument (bad JSON or scene, unreadable mesh), NotFound (scene or mesh file
    missing); mesh errors name the field, e.g. "objects[1].mesh.path: ...".
    """
    if isinstance(scene, scene_pb2.Scene):
        message = scene_pb2.Scene()
        message.CopyFrom(scene)
    elif isinstance(scene, dict):
        try:
            text = json.dumps(scene)
        except (TypeError, ValueError) as e:
            raise errors.InvalidArgument("scene dict: not JSON-serialisable: %s" % e) from None
        message = _parse(text, "scene dict")
    elif isinstance(scene, (str, os.PathLike)) and not (isinstance(scene, str) and scene.lstrip().startswith("{")):
        path = os.fspath(scene)
        try:
            with open(path, "rb") as f:
                text = f.read().decode("utf-8")
        except FileNotFoundError:
            raise errors.NotFound("%s: cannot read scene file" % path) from None
        except (OSError, UnicodeDecodeError) as e:
            raise errors.InvalidArgument("%s: cannot read scene file: %s" % (path, e)) from None
        message = _parse(text, path)
        if scene_dir is None:
            scene_dir = os.path.dirname(path)
    elif isinstance(scene, (str, bytes)):
        message = _parse(scene, "scene JSON")
    else:
        raise TypeError("scene: expected a path, a JSON string, a dict or an mpm.v1.Scene, got %s"
                        % type(scene).__name__)
    embed_meshes(message, scene_dir=scene_dir, mesh_path=mesh_path)
    return message


def check_enums(message):
    """Raises InvalidArgument (also a ValueError) unless every enum field of `message` (e.g. an
    mpm.v1.Scene; nested messages, repeated fields and map values included) holds one of its
    enum's values. proto3 enums are open: JSON's "behavior": 7 parses and is kept as 7, which no
    daemon knows. The details say each problem on a line with its field path, as `mpmctl
    submit` and the daemon do (server/scene/enum_check.h):
    "domain.walls.behavior: 7 is not a known WallBehavior".
    """
    problems = []
    _enum_problems(message, "", problems)
    if problems:
        raise errors.InvalidArgument("\n".join(problems))


def _enum_problems(message, path, problems):
    for field, value in message.ListFields():
        name = path + ("." if path else "") + field.name
        if field.message_type is not None and field.message_type.GetOptions().map_entry:
            entry = field.message_type.fields_by_name["value"]
            items = [("%s[%s]" % (name, json.dumps(k)), value[k]) for k in sorted(value)]
        elif field.label == field.LABEL_REPEATED:
            entry, items = field, [("%s[%d]" % (name, i), v) for i, v in enumerate(value)]
        else:
            entry, items = field, [(name, value)]
        for item_path, item in items:
            if entry.type == entry.TYPE_MESSAGE:
                _enum_problems(item, item_path, problems)
            elif entry.type == entry.TYPE_ENUM and entry.enum_type.values_by_number.get(item) is None:
                problems.append("%s: %d is not a known %s" % (item_path, item, entry.enum_type.name))


def embed_meshes(scene, scene_dir=None, mesh_path=None):
    """Replaces every Object.mesh.path of `scene` (an mpm.v1.Scene, changed in place) by the bytes."""
    for i, obj in enumerate(scene.objects):
        if obj.WhichOneof("shape") != "mesh" or not obj.mesh.path:
            continue
        field = "objects[%d].mesh.path" % i
        try:
            resolved = resolve_mesh_path(obj.mesh.path, scene_dir, mesh_path)
        except errors.MpmError as e:
            raise type(e)("%s: %s" % (field, e.details)) from None
        try:
            with open(resolved, "rb") as f:
                data = f.read()
        except OSError:
            raise errors.InvalidArgument("%s: cannot read %s" % (field, resolved)) from None
        ext = os.path.splitext(resolved)[1].lstrip(".").lower()
        obj.mesh.ClearField("path")
        obj.mesh.data = data
        obj.mesh.format = ext
    return scene
