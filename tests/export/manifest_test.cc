// ExportManifest: exact round trips through the file, merging frames of a resumed export, and
// strict parsing with errors that name the field; colliders listed apart from objects, only
// when there are any.
#include "export/manifest.h"
#include "support/test_files.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace mpm {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

ManifestFrame Frame(std::int64_t index, double time, const std::string& object = "bunny") {
  ManifestFrame frame;
  frame.index = index;
  frame.time = time;
  const std::string number = std::to_string(index);
  const std::string padded = std::string(4 - std::min<std::size_t>(4, number.size()), '0') + number;
  frame.files.push_back({"frame_" + padded + "_" + object + ".obj", ManifestFileKind::kMesh, object,
                         "obj", 1000u + static_cast<std::uint64_t>(index), 0xCBF43926u});
  frame.files.push_back({"frame_" + padded + "_particles.ply", ManifestFileKind::kParticles, "",
                         "ply", 1ull << 40, 0xFFFFFFFFu});
  return frame;
}

ExportManifest Sample() {
  ExportManifest m;
  m.scene = "default \"quoted\" \xC3\xA9";
  m.frame_duration = 1.0 / 120;
  m.frame_count = 120;
  m.materials = {{"fluid", "fluid"}, {"packed_snow", "snow"}};
  m.objects = {{"bunny", "fluid", "fluid"}, {"ball", "packed_snow", "snow"}};
  for (std::int64_t i : {0, 1, 2, 119}) EXPECT_TRUE(m.AddFrame(Frame(i, i / 120.0)).ok());
  m.frames[1].time = 0.1 + 0.2;  // a double without a short decimal form
  return m;
}

class ManifestTest : public ::testing::Test {
 protected:

  test::TestDir dir_holder_{"manifest"};
  const fs::path dir_ = dir_holder_.path();
};

// The error ParseManifest gives for the sample's JSON with `from` replaced by `to`.
std::string ErrorFor(const std::string& from, const std::string& to) {
  std::string text = EncodeManifest(Sample());
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at == std::string::npos) return "";
  text.replace(at, from.size(), to);
  ExportManifest m;
  const Status s = ParseManifest(text, "manifest.json", &m);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument) << from << " -> " << to;
  EXPECT_TRUE(m.frames.empty());
  return s.message();
}

TEST_F(ManifestTest, RoundTripThroughTheFileIsExact) {
  const ExportManifest m = Sample();
  const fs::path path = dir_ / kManifestFileName;
  ASSERT_TRUE(WriteManifest(path, m).ok());
  ExportManifest back;
  const Status s = ReadManifest(path, &back);
  ASSERT_TRUE(s.ok()) << s.ToString();
  EXPECT_EQ(back, m);
  EXPECT_EQ(back.frames[1].time, 0.1 + 0.2);
  EXPECT_EQ(back.frames[0].files[1].bytes, 1ull << 40);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 1);
}

TEST_F(ManifestTest, JsonIsPrettyWithKeysInDocumentedOrder) {
  ExportManifest m;
  m.scene = "s";
  m.frame_duration = 0.5;
  m.frame_count = 2;
  m.materials = {{"fluid", "fluid"}};
  m.objects = {{"b", "fluid", "fluid"}};
  ASSERT_TRUE(m.AddFrame({1, 0.5, {{"frame_0001_b.glb", ManifestFileKind::kMesh, "b", "glb", 7, 42}}}).ok());
  EXPECT_EQ(EncodeManifest(m), R"({
  "manifest_version": 1,
  "scene": "s",
  "frame_duration": 0.5,
  "frame_count": 2,
  "materials": [
    {
      "name": "fluid",
      "type": "fluid"
    }
  ],
  "objects": [
    {
      "name": "b",
      "material": "fluid",
      "material_type": "fluid"
    }
  ],
  "frames": [
    {
      "index": 1,
      "time": 0.5,
      "files": [
        {
          "path": "frame_0001_b.glb",
          "kind": "mesh",
          "object": "b",
          "format": "glb",
          "bytes": 7,
          "crc32": 42
        }
      ]
    }
  ]
}
)");
}

TEST_F(ManifestTest, CollidersAreListedApartFromObjectsWithTheirFiles) {
  ExportManifest m = Sample();
  m.colliders = {{"floor", "plane"}, {"pusher", "box"}};
  m.frames[0].files.push_back({"frame_0000_floor.obj", ManifestFileKind::kCollider, "floor", "obj", 300, 7});
  const std::string text = EncodeManifest(m);
  EXPECT_THAT(text, HasSubstr(R"("colliders": [
    {
      "name": "floor",
      "shape": "plane"
    },
    {
      "name": "pusher",
      "shape": "box"
    }
  ],
  "frames": [)"));
  EXPECT_THAT(text, HasSubstr(R"("kind": "collider",
          "object": "floor",)"));
  EXPECT_LT(text.find("\"objects\""), text.find("\"colliders\""));
  ExportManifest back;
  ASSERT_TRUE(ParseManifest(text, "manifest.json", &back).ok());
  EXPECT_EQ(back, m);
  // Without colliders the key is absent (as before colliders), and such files still read.
  EXPECT_THAT(EncodeManifest(Sample()), ::testing::Not(HasSubstr("colliders")));
  ASSERT_TRUE(ParseManifest(EncodeManifest(Sample()), "manifest.json", &back).ok());
  EXPECT_TRUE(back.colliders.empty());
  // Strict as the rest.
  std::string bad = text;
  bad.replace(bad.find("\"shape\": \"box\""), 14, "\"shape\": 3");
  EXPECT_THAT(ParseManifest(bad, "manifest.json", &back).message(),
              HasSubstr("colliders[1].shape: expected a string, got integer 3"));
  bad = text;
  bad.replace(bad.find("\"kind\": \"collider\""), 18, "\"kind\": \"wall\"");
  EXPECT_THAT(ParseManifest(bad, "manifest.json", &back).message(),
              HasSubstr("kind: \"wall\" is not \"mesh\", \"particles\" or \"collider\""));
}

TEST_F(ManifestTest, AddFrameKeepsFramesSortedAndUnique) {
  ExportManifest m;
  m.frame_count = 100;
  for (std::int64_t i : {5, 1, 9, 3}) ASSERT_TRUE(m.AddFrame(Frame(i, 0)).ok());
  // A resumed export re-exports frame 5 and adds 7 and 0.
  ManifestFrame again = Frame(5, 0.25, "ball");
  ASSERT_TRUE(m.AddFrame(again).ok());
  ASSERT_TRUE(m.AddFrame(Frame(7, 0)).ok());
  ASSERT_TRUE(m.AddFrame(Frame(0, 0)).ok());
  std::vector<std::int64_t> indices;
  for (const ManifestFrame& f : m.frames) indices.push_back(f.index);
  EXPECT_EQ(indices, (std::vector<std::int64_t>{0, 1, 3, 5, 7, 9}));
  ASSERT_NE(m.FindFrame(5), nullptr);
  EXPECT_EQ(*m.FindFrame(5), again) << "the re-exported frame replaced the old one";
  EXPECT_EQ(m.FindFrame(4), nullptr);
  EXPECT_EQ(m.FindFrame(10), nullptr);

  // Duplicate paths within a frame are refused and change nothing.
  ManifestFrame twice = Frame(2, 0);
  twice.files.push_back(twice.files[0]);
  const Status s = m.AddFrame(twice);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr("frame 2: file \"frame_0002_bunny.obj\" is listed twice"));
  EXPECT_EQ(m.FindFrame(2), nullptr);
  EXPECT_EQ(m.frames.size(), 6u);
}

TEST_F(ManifestTest, ResumedExportMergesWithTheFileOnDisk) {
  const fs::path path = dir_ / kManifestFileName;
  ExportManifest first = Sample();
  ASSERT_TRUE(WriteManifest(path, first).ok());
  ExportManifest resumed;
  ASSERT_TRUE(ReadManifest(path, &resumed).ok());
  for (std::int64_t i : {2, 3, 4}) ASSERT_TRUE(resumed.AddFrame(Frame(i, i / 120.0, "ball")).ok());
  ASSERT_TRUE(WriteManifest(path, resumed).ok());
  ExportManifest back;
  ASSERT_TRUE(ReadManifest(path, &back).ok());
  ASSERT_EQ(back.frames.size(), 6u);
  std::vector<std::int64_t> indices;
  for (const ManifestFrame& f : back.frames) indices.push_back(f.index);
  EXPECT_EQ(indices, (std::vector<std::int64_t>{0, 1, 2, 3, 4, 119}));
  EXPECT_EQ(back.FindFrame(2)->files[0].object, "ball");
  EXPECT_EQ(*back.FindFrame(1), first.frames[1]);
}

TEST_F(ManifestTest, MissingWrongOrUnknownFieldsAreNamed) {
  EXPECT_EQ(ErrorFor("\"scene\": ", "\"scenery\": "), "manifest.json: scene: missing");
  EXPECT_EQ(ErrorFor("\"frame_count\": 120", "\"frame_count\": \"120\""),
            "manifest.json: frame_count: expected a 64-bit integer, got string");
  EXPECT_EQ(ErrorFor("\"frame_count\": 120", "\"frame_count\": 120.5"),
            "manifest.json: frame_count: expected a 64-bit integer, got number 120.5");
  EXPECT_EQ(ErrorFor("\"manifest_version\": 1", "\"manifest_version\": 2"),
            "manifest.json: manifest_version: 2 is not supported (only 1)");
  EXPECT_EQ(ErrorFor("\"materials\": [", "\"extra\": 1, \"materials\": ["),
            "manifest.json: extra: unknown field");
  EXPECT_EQ(ErrorFor("\"type\": \"snow\"", "\"type\": 3"),
            "manifest.json: materials[1].type: expected a string, got integer 3");
  EXPECT_EQ(ErrorFor("\"material_type\": \"snow\"", "\"materialtype\": \"snow\""),
            "manifest.json: objects[1].material_type: missing");
  EXPECT_EQ(ErrorFor("\"crc32\": 4294967295", "\"crc32\": 4294967296"),
            "manifest.json: frames[0].files[1].crc32: expected an unsigned 32-bit integer, got "
            "integer 4294967296");
  EXPECT_EQ(ErrorFor("\"crc32\": 4294967295", "\"crc32\": \"ffffffff\""),
            "manifest.json: frames[0].files[1].crc32: expected an unsigned 32-bit integer, got "
            "string");
  EXPECT_EQ(ErrorFor("\"bytes\": 1000", "\"bytes\": -1"),
            "manifest.json: frames[0].files[0].bytes: expected an unsigned integer, got integer -1");
  EXPECT_EQ(ErrorFor("\"kind\": \"mesh\"", "\"kind\": \"volume\""),
            "manifest.json: frames[0].files[0].kind: \"volume\" is not \"mesh\", \"particles\" or \"collider\"");
  EXPECT_EQ(ErrorFor("\"time\": 0.0", "\"time\": null"),
            "manifest.json: frames[0].time: expected a number, got null");
  EXPECT_EQ(ErrorFor("\"files\": [", "\"files\": {}, \"x\": ["),
            "manifest.json: frames[0].x: unknown field");
  EXPECT_EQ(ErrorFor("\"frames\": [", "\"frames\": 3, \"y\": ["), "manifest.json: y: unknown field");
  EXPECT_EQ(ErrorFor("\"objects\": [", "\"objects\": {}, \"o\": ["), "manifest.json: o: unknown field");
  ExportManifest m;
  EXPECT_EQ(ParseManifest("[1, 2]", "manifest.json", &m).message(),
            "manifest.json: (top level): expected an object, got array");
  EXPECT_THAT(ErrorFor("\"scene\"", "scene"), HasSubstr("manifest.json: not valid JSON: "));
  EXPECT_THAT(ErrorFor("\"scene\"", "scene"), HasSubstr("line 3"));
}

TEST_F(ManifestTest, ValuesOutsideTheirRangeAreNamed) {
  EXPECT_EQ(ErrorFor("\"index\": 119", "\"index\": 120"),
            "manifest.json: frames[3].index: 120 is not in [0, frame_count = 120)");
  EXPECT_EQ(ErrorFor("\"index\": 2", "\"index\": 1"),
            "manifest.json: frames[2].index: 1 after 1: frames must be sorted by index and unique");
  EXPECT_EQ(ErrorFor("\"index\": 0", "\"index\": -1"),
            "manifest.json: frames[0].index: -1 is not in [0, frame_count = 120)");
  EXPECT_EQ(ErrorFor("\"frame_count\": 120", "\"frame_count\": -1"),
            "manifest.json: frame_count: must be >= 0");
  EXPECT_EQ(ErrorFor("\"frame_duration\": 0.008333333333333333", "\"frame_duration\": -1"),
            "manifest.json: frame_duration: must be finite and >= 0");
  // Paths must stay inside the export folder.
  const std::string path = "\"path\": \"frame_0000_bunny.obj\"";
  EXPECT_EQ(ErrorFor(path, "\"path\": \"../../etc/passwd\""),
            "manifest.json: frames[0].files[0].path: \"../../etc/passwd\" has a \"..\" component: "
            "expected a relative path inside the export folder");
  EXPECT_THAT(ErrorFor(path, "\"path\": \"/etc/passwd\""), HasSubstr("\"/etc/passwd\" absolute"));
  EXPECT_THAT(ErrorFor(path, "\"path\": \"\""), HasSubstr("\"\" empty"));
  EXPECT_THAT(ErrorFor(path, "\"path\": \"a//b\""), HasSubstr("has an empty component"));
  EXPECT_THAT(ErrorFor(path, "\"path\": \"a\\\\b\""), HasSubstr("contains '\\'"));
  EXPECT_THAT(ErrorFor(path, "\"path\": \"C:x\""), HasSubstr("contains ':'"));
  EXPECT_THAT(ErrorFor(path, "\"path\": \"a\\nb\""), HasSubstr("contains a control character"));
  EXPECT_EQ(ErrorFor(path, "\"path\": \"frame_0001_bunny.obj\""),
            "manifest.json: frames[1].files[0].path: \"frame_0001_bunny.obj\" is listed twice");
  // A subfolder is fine.
  std::string text = EncodeManifest(Sample());
  text.replace(text.find(path), path.size(), "\"path\": \"meshes/frame_0000_bunny.obj\"");
  ExportManifest m;
  EXPECT_TRUE(ParseManifest(text, "manifest.json", &m).ok());
}

TEST_F(ManifestTest, WriteRefusesAnInvalidManifestAndReadNamesTheFile) {
  ExportManifest m = Sample();
  m.frames.back().index = 500;
  const fs::path path = dir_ / kManifestFileName;
  Status s = WriteManifest(path, m);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(s.message(), "cannot write " + path.string() +
                             ": frames[3].index: 500 is not in [0, frame_count = 120)");
  EXPECT_FALSE(fs::exists(path));

  ExportManifest back;
  s = ReadManifest(path, &back);
  EXPECT_EQ(s.code(), StatusCode::kNotFound);
  EXPECT_THAT(s.message(), HasSubstr(path.string()));
  std::ofstream(path) << "{\"manifest_version\": 1}";
  s = ReadManifest(path, &back);
  EXPECT_EQ(s.message(), path.string() + ": scene: missing");
}

}  // namespace
}  // namespace mpm
