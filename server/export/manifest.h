// The manifest of an export folder: one JSON file, `manifest.json`, beside the frame files,
// that says what the run was (scene, frame duration, frame count, objects, materials) and,
// per exported frame, which files hold it with their sizes and CRC-32s (checksum.h), so that a
// viewer can load a sequence without listing the folder and a client resuming a download can
// tell complete files from missing or damaged ones.
//
// JSON (pretty-printed, keys in this order; times in s):
//
//   {
//     "manifest_version": 1,
//     "scene": "default",
//     "frame_duration": 0.008333333333333333,
//     "frame_count": 120,                       <- frames of the whole run
//     "materials": [{"name": "fluid", "type": "fluid"}, ...],
//     "objects": [{"name": "bunny", "material": "fluid", "material_type": "fluid"}, ...],
//     "colliders": [{"name": "floor", "shape": "plane"}, ...],   <- only when there are any
//     "frames": [                               <- sorted by index, unique
//       {"index": 42, "time": 0.35,
//        "files": [{"path": "frame_0042_bunny.obj", "kind": "mesh", "object": "bunny",
//                   "format": "obj", "bytes": 18234, "crc32": 3421780262},
//                  {"path": "frame_0042_floor.obj", "kind": "collider", "object": "floor",
//                   "format": "obj", "bytes": 412, "crc32": 77102933},
//                  {"path": "frame_0042_particles.ply", "kind": "particles", "object": "",
//                   "format": "ply", "bytes": 1400175, "crc32": 1182720000}]}
//     ]
//   }
//
// Particle files' material and object ids (particle_ply.h) index `materials` and `objects`.
// `colliders` lists the colliders whose surfaces the frames carry (one "collider" file each
// per frame, `object` naming the collider); a manifest without colliders has no such key, as
// manifests written before colliders.
// `path` is relative to the manifest's folder, '/'-separated, without "..": ReadManifest
// refuses anything else so that a downloaded manifest cannot point outside its folder.
// Numbers are written so that they read back exactly (doubles shortest round-trip).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "base/status.h"

namespace mpm {

inline constexpr std::string_view kManifestFileName = "manifest.json";
inline constexpr int kManifestVersion = 1;

struct ManifestMaterial {
  std::string name;  // the scene's material name, e.g. "packed_snow"
  std::string type;  // its constitutive model: "fluid", "elastic", "snow", ...

  bool operator==(const ManifestMaterial&) const = default;
};

struct ManifestObject {
  std::string name;           // the scene's object name (files use its sanitised form)
  std::string material;       // its material's name
  std::string material_type;  // that material's type

  bool operator==(const ManifestObject&) const = default;
};

// A collider whose surface goes out with every frame.
struct ManifestCollider {
  std::string name;   // the scene's collider name (files use its sanitised form)
  std::string shape;  // "plane", "box", "sphere", "cylinder" or "mesh"

  bool operator==(const ManifestCollider&) const = default;
};

enum class ManifestFileKind { kMesh, kParticles, kCollider };

struct ManifestFile {
  std::string path;  // relative to the export folder, e.g. "frame_0042_bunny.obj"
  ManifestFileKind kind = ManifestFileKind::kMesh;  // JSON: "mesh", "particles" or "collider"
  std::string object;  // the object a mesh is of, the collider a collider's; empty for particles
  std::string format;  // "obj", "ply", "glb" (MeshFormatName), "ply" for particles
  std::uint64_t bytes = 0;
  std::uint32_t crc32 = 0;

  bool operator==(const ManifestFile&) const = default;
};

struct ManifestFrame {
  std::int64_t index = 0;  // 0 <= index < frame_count
  double time = 0;         // simulated time of the frame (s)
  std::vector<ManifestFile> files;

  bool operator==(const ManifestFrame&) const = default;
};

struct ExportManifest {
  std::string scene;          // the scene's name (e.g. its file's stem)
  double frame_duration = 0;  // s between frames
  std::int64_t frame_count = 0;
  std::vector<ManifestObject> objects;
  std::vector<ManifestMaterial> materials;
  std::vector<ManifestCollider> colliders;
  std::vector<ManifestFrame> frames;  // sorted by index, unique

  // Inserts `frame`, or replaces the frame of the same index (a re-exported frame), keeping
  // `frames` sorted. kInvalidArgument, leaving the manifest as it was, if two of its files
  // have the same path.
  Status AddFrame(ManifestFrame frame);
  // The frame of `index`, or null.
  const ManifestFrame* FindFrame(std::int64_t index) const;

  bool operator==(const ExportManifest&) const = default;
};

// The manifest's JSON text (pretty, 2-space indent, final newline).
std::string EncodeManifest(const ExportManifest& manifest);

// Parses JSON text into *manifest (replaced; empty on error). Strict: every field above is
// required with its type, no other field is allowed, manifest_version must be 1, frames must
// be sorted and unique with 0 <= index < frame_count, paths as above, kind "mesh",
// "particles" or "collider", crc32 < 2^32; only `colliders` may be absent (none). Errors are kInvalidArgument "<name>: <field path>: <reason>",
// e.g. "manifest.json: frames[3].files[0].crc32: expected an unsigned 32-bit integer, got
// string"; a JSON syntax error gives the byte offset.
Status ParseManifest(std::string_view text, std::string_view name, ExportManifest* manifest);

// Writes EncodeManifest(manifest) to `path` atomically (atomic_file.h).
Status WriteManifest(const std::filesystem::path& path, const ExportManifest& manifest);
// Reads and parses `path` (kNotFound if there is none; ParseManifest's errors naming `path`).
Status ReadManifest(const std::filesystem::path& path, ExportManifest* manifest);

}  // namespace mpm
