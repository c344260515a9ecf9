// fuzz_corpus OUTDIR SCENES_DIR [ASSIMP_MODELS_DIR]: writes the seed inputs of the fuzz targets,
// one folder per target (scripts/fuzz.sh runs it into build-fuzz before fuzzing):
//   OUTDIR/scene         SCENES_DIR/*.json with mesh paths replaced by an embedded OBJ cube, and
//                        the hostile scenes of tests/support/hostile_scenes.h
//   OUTDIR/mesh          format byte (mesh_formats.h) + file, for the small model files (at most
//                        16 KiB, a few per format) under ASSIMP_MODELS_DIR, and the OBJ cube
//   OUTDIR/frame         delimited mpm.v1.FrameChunk streams of encoded frames (frame_fuzz.cc)
//   OUTDIR/particle_ply  particle PLY files with each set of properties
// Exit status 1 when a file cannot be read or written.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <google/protobuf/io/zero_copy_stream_impl_lite.h>
#include <google/protobuf/util/delimited_message_util.h>

#include "export/particle_ply.h"
#include "fuzz/mesh_formats.h"
#include "scene/scene_json.h"
#include "support/hostile_scenes.h"
#include "support/test_files.h"
#include "support/test_frames.h"
#include "wire/frame_codec.h"
#include "wire/frame_proto.h"

namespace mpm {
namespace {

namespace fs = std::filesystem;

constexpr std::uintmax_t kMaxModelBytes = 16 << 10;
constexpr int kModelsPerFormat = 4;

constexpr char kCubeObj[] =
    "v -0.5 -0.5 -0.5\nv 0.5 -0.5 -0.5\nv 0.5 0.5 -0.5\nv -0.5 0.5 -0.5\n"
    "v -0.5 -0.5 0.5\nv 0.5 -0.5 0.5\nv 0.5 0.5 0.5\nv -0.5 0.5 0.5\n"
    "f 1 3 2\nf 1 4 3\nf 5 6 7\nf 5 7 8\nf 1 2 6\nf 1 6 5\n"
    "f 4 7 3\nf 4 8 7\nf 1 5 8\nf 1 8 4\nf 2 3 7\nf 2 7 6\n";

bool Write(const fs::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) std::fprintf(stderr, "fuzz_corpus: cannot write %s\n", path.c_str());
  return static_cast<bool>(out);
}

bool SceneSeeds(const fs::path& out, const fs::path& scenes) {
  bool ok = Write(out / "hostile_huge_box.json", test::kHugeBoxScene) &&
            Write(out / "hostile_embedded_cube.json", test::kEmbeddedCubeScene) &&
            Write(out / "hostile_nff_outside.json", test::kNffOutsideScene);
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(scenes, ec)) {
    if (e.path().extension() != ".json") continue;
    v1::Scene scene;
    if (Status s = LoadSceneFile(e.path().string(), &scene); !s.ok()) {
      std::fprintf(stderr, "fuzz_corpus: %s\n", s.ToString().c_str());
      return false;
    }
    for (v1::Object& o : *scene.mutable_objects()) {
      if (!o.has_mesh() || o.mesh().path().empty()) continue;
      o.mutable_mesh()->clear_path();
      o.mutable_mesh()->set_format("obj");
      o.mutable_mesh()->set_data(kCubeObj);
    }
    ok = Write(out / e.path().filename(), SceneToJson(scene)) && ok;
  }
  if (ec) std::fprintf(stderr, "fuzz_corpus: %s: %s\n", scenes.c_str(), ec.message().c_str());
  return ok && !ec;
}

bool MeshSeeds(const fs::path& out, const fs::path& models) {
  std::map<std::string, int> index, taken;
  for (std::size_t i = 0; i < fuzz::kMeshFormats.size(); ++i) index[std::string(fuzz::kMeshFormats[i])] = int(i);
  bool ok = Write(out / "obj_cube", std::string(1, char(index["obj"])) + kCubeObj) &&
            Write(out / "guess_cube", std::string(1, char(index[""])) + kCubeObj);
  if (models.empty()) return ok;
  std::error_code ec;
  for (const fs::directory_entry& e : fs::recursive_directory_iterator(models, ec)) {
    if (!e.is_regular_file() || e.file_size() > kMaxModelBytes) continue;
    std::string ext = e.path().extension().string();
    for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
    if (ext.size() < 2) continue;
    const auto format = index.find(ext.substr(1));
    if (format == index.end() || taken[format->first]++ >= kModelsPerFormat) continue;
    const std::string name = format->first + "_" + e.path().filename().string();
    ok = Write(out / name, std::string(1, char(format->second)) + test::ReadBytes(e.path())) && ok;
  }
  if (ec) std::fprintf(stderr, "fuzz_corpus: %s: %s\n", models.c_str(), ec.message().c_str());
  return ok && !ec;
}

// `frames` encoded as `spec` asks, as one StreamFrames response: per frame a header chunk, its
// data in two chunks and the end chunk.
bool FrameSeed(const fs::path& path, const std::vector<Frame>& frames, const FrameContentSpec& spec) {
  std::string bytes;
  google::protobuf::io::StringOutputStream stream(&bytes);
  auto put = [&](const v1::FrameChunk& chunk) {
    return google::protobuf::util::SerializeDelimitedToZeroCopyStream(chunk, &stream);
  };
  for (const Frame& frame : frames) {
    EncodedFrame e;
    if (Status s = EncodeFrame(frame, spec, Eigen::Vector3d(1, 0.5, 1), &e); !s.ok()) {
      std::fprintf(stderr, "fuzz_corpus: %s: %s\n", path.c_str(), s.ToString().c_str());
      return false;
    }
    for (std::size_t o = 0; o < frame.meshes.size(); ++o) {
      e.header.object_names.push_back("object_" + std::to_string(o));
      e.header.object_materials.push_back("water");
    }
    v1::FrameChunk header, first, second, end;
    ToProto(e.header, header.mutable_header());
    first.set_data(e.bytes.substr(0, e.bytes.size() / 2));
    second.set_data(e.bytes.substr(e.bytes.size() / 2));
    ToProto(FrameEnd{frame.index, e.crc32, e.header.total_bytes}, end.mutable_end());
    if (!put(header) || !put(first) || !put(second) || !put(end)) return false;
  }
  return Write(path, bytes);
}

bool FrameSeeds(const fs::path& out) {
  FrameContentSpec all;
  all.velocity = all.material = all.object = all.meshes = true;
  FrameContentSpec quantised;
  quantised.encoding = PositionEncoding::kUint16;
  quantised.object = true;
  FrameContentSpec meshes;
  meshes.particles = false;
  meshes.meshes = true;
  Frame empty;
  empty.meshes.resize(1);
  return FrameSeed(out / "everything", {test::MakeFrame(3, 2)}, all) &&
         FrameSeed(out / "uint16", {test::MakeFrame(4, 0)}, quantised) &&
         FrameSeed(out / "meshes_only", {test::MakeFrame(2, 1)}, meshes) &&
         FrameSeed(out / "two_frames", {test::MakeFrame(2, 0), test::MakeFrame(1, 0)}, FrameContentSpec{}) &&
         FrameSeed(out / "empty", {empty}, all);
}

bool ParticlePlySeeds(const fs::path& out) {
  const Frame f = test::MakeFrame(3, 0);
  const std::vector<float> none;
  const std::vector<std::uint16_t> no_ids;
  bool ok = true;
  for (int mask = 0; mask < 8; ++mask) {
    const ParticleFrameView view{f.positions, mask & 1 ? f.velocities : none,
                                 mask & 2 ? f.material : no_ids, mask & 4 ? f.object : no_ids};
    std::string bytes;
    ok = EncodeParticlePly(view, &bytes).ok() && Write(out / ("attributes_" + std::to_string(mask)), bytes) && ok;
  }
  std::string empty, commented;
  ok = EncodeParticlePly({}, &empty).ok() && Write(out / "empty", empty) && ok;
  if (EncodeParticlePly({f.positions, {}, {}, {}}, &commented).ok())
    ok = Write(out / "comment", commented.insert(4, "comment written by fuzz_corpus\n")) && ok;
  return ok;
}

int Main(int argc, char** argv) {
  if (argc < 3 || argc > 4) {
    std::fprintf(stderr, "usage: fuzz_corpus OUTDIR SCENES_DIR [ASSIMP_MODELS_DIR]\n");
    return 2;
  }
  const fs::path out = argv[1];
  for (const char* target : {"scene", "mesh", "frame", "particle_ply"}) fs::create_directories(out / target);
  bool ok = SceneSeeds(out / "scene", argv[2]);
  ok = MeshSeeds(out / "mesh", argc == 4 ? argv[3] : "") && ok;
  ok = FrameSeeds(out / "frame") && ok;
  ok = ParticlePlySeeds(out / "particle_ply") && ok;
  return ok ? 0 : 1;
}

}  // namespace
}  // namespace mpm

int main(int argc, char** argv) { return mpm::Main(argc, argv); }
