// FrameExporter: a frame's particle PLY, one mesh file per object and per collider, listed in manifest.json
// with their sizes and CRC-32s; HasFrame for intact, missing and damaged files; resuming an
// export of the same run, refusing another run's folder, keeping files of another format.
// RunManifest: the distinct materials in order of first use.
#include "export/frame_export.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "base/checksum.h"
#include "support/test_frames.h"
#include "support/test_files.h"

namespace mpm {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

ExportManifest Base(const std::string& scene = "drop") {
  return RunManifest(scene, 0.01, 8, {{"water", "fluid", "fluid"}, {"jelly", "soft", "elastic"}});
}

class FrameExportTest : public ::testing::Test {
 protected:
  void SetUp() override {
    fs::remove_all(dir_);  // the exporter makes the folder
    settings_.dir = dir_;
    frame_ = test::MakeFrame(20, 2);
    frame_.index = 3;
  }

  test::TestDir dir_holder_{"frame_export"};
  const fs::path dir_ = dir_holder_.path();
  ExportSettings settings_;
  Frame frame_;
};

TEST(RunManifestTest, DistinctMaterialsInOrderOfFirstUse) {
  const ExportManifest m = RunManifest("s", 0.5, 3, {{"a", "soft", "elastic"}, {"b", "water", "fluid"},
                                                     {"c", "soft", "snow"}});
  EXPECT_EQ(m.scene, "s");
  EXPECT_EQ(m.frame_duration, 0.5);
  EXPECT_EQ(m.frame_count, 3);
  ASSERT_EQ(m.objects.size(), 3u);
  EXPECT_EQ(m.objects[2], (ManifestObject{"c", "soft", "snow"}));
  EXPECT_EQ(m.materials, (std::vector<ManifestMaterial>{{"soft", "elastic"}, {"water", "fluid"}}));
  EXPECT_TRUE(m.frames.empty());
}

TEST_F(FrameExportTest, WritesTheFilesAndListsThem) {
  FrameExporter exporter;
  ASSERT_TRUE(exporter.Open(settings_, Base()).ok());
  EXPECT_FALSE(exporter.HasFrame(3));
  ASSERT_TRUE(exporter.Write(frame_).ok());
  EXPECT_TRUE(exporter.HasFrame(3));
  EXPECT_FALSE(exporter.HasFrame(4));
  const ManifestFrame* f = exporter.manifest().FindFrame(3);
  ASSERT_NE(f, nullptr);
  EXPECT_EQ(f->time, frame_.time);
  std::vector<std::string> paths;
  for (const ManifestFile& file : f->files) {
    paths.push_back(file.path);
    FileDigest digest;
    ASSERT_TRUE(DigestFile(dir_ / file.path, &digest).ok()) << file.path;
    EXPECT_EQ(digest.bytes, file.bytes) << file.path;
    EXPECT_EQ(digest.crc32, file.crc32) << file.path;
  }
  EXPECT_THAT(paths, ::testing::UnorderedElementsAre("frame_0003_particles.ply", "frame_0003_water.obj",
                                                     "frame_0003_jelly.obj"));
  ExportManifest on_disk;
  ASSERT_TRUE(ReadManifest(exporter.manifest_path(), &on_disk).ok());
  EXPECT_EQ(on_disk, exporter.manifest());
}

TEST_F(FrameExportTest, DamagedOrMissingFilesAreNotThere) {
  FrameExporter exporter;
  ASSERT_TRUE(exporter.Open(settings_, Base()).ok());
  ASSERT_TRUE(exporter.Write(frame_).ok());
  ASSERT_TRUE(exporter.HasFrame(3));
  {
    std::fstream ply(dir_ / "frame_0003_particles.ply", std::ios::in | std::ios::out | std::ios::binary);
    ply.seekp(-1, std::ios::end);
    ply.put('\x7f');
  }
  EXPECT_FALSE(exporter.HasFrame(3));
  ASSERT_TRUE(exporter.Write(frame_).ok());  // written again
  EXPECT_TRUE(exporter.HasFrame(3));
  fs::remove(dir_ / "frame_0003_jelly.obj");
  EXPECT_FALSE(exporter.HasFrame(3));
}

TEST_F(FrameExportTest, ResumesItsOwnRunAndRefusesAnother) {
  {
    FrameExporter first;
    ASSERT_TRUE(first.Open(settings_, Base()).ok());
    ASSERT_TRUE(first.Write(frame_).ok());
  }
  FrameExporter again;
  ASSERT_TRUE(again.Open(settings_, Base()).ok());
  EXPECT_TRUE(again.HasFrame(3));
  FrameExporter other;
  const Status s = other.Open(settings_, Base("splash"));
  EXPECT_EQ(s.code(), StatusCode::kFailedPrecondition);
  EXPECT_THAT(s.message(), HasSubstr("belongs to another run (scene \"drop\", 8 frames)"));
}

TEST_F(FrameExportTest, AnotherMeshFormatKeepsTheFirstFiles) {
  {
    FrameExporter obj;
    ASSERT_TRUE(obj.Open(settings_, Base()).ok());
    ASSERT_TRUE(obj.Write(frame_).ok());
  }
  settings_.particles = false;
  settings_.mesh_format = MeshFormat::kPly;
  FrameExporter ply;
  ASSERT_TRUE(ply.Open(settings_, Base()).ok());
  EXPECT_FALSE(ply.HasFrame(3));  // no PLY meshes yet
  ASSERT_TRUE(ply.Write(frame_).ok());
  EXPECT_TRUE(ply.HasFrame(3));
  std::vector<std::string> paths;
  for (const ManifestFile& file : ply.manifest().FindFrame(3)->files) paths.push_back(file.path);
  EXPECT_THAT(paths, ::testing::UnorderedElementsAre("frame_0003_particles.ply", "frame_0003_water.obj",
                                                     "frame_0003_jelly.obj", "frame_0003_water.ply",
                                                     "frame_0003_jelly.ply"));
}

TEST_F(FrameExportTest, WritesAMeshFilePerColliderListedApart) {
  const ExportManifest base = RunManifest("drop", 0.01, 8, {{"water", "fluid", "fluid"}, {"jelly", "soft", "elastic"}},
                                          {{"floor", "plane"}, {"pusher", "box"}});
  frame_.collider_meshes = {test::MakeFrame(0, 1).meshes[0], test::MakeFrame(0, 2).meshes[1]};
  settings_.mesh_format = MeshFormat::kPly;
  {
    FrameExporter exporter;
    ASSERT_TRUE(exporter.Open(settings_, base).ok());
    ASSERT_TRUE(exporter.Write(frame_).ok());
    EXPECT_TRUE(exporter.HasFrame(3));
    std::vector<std::string> colliders;
    for (const ManifestFile& file : exporter.manifest().FindFrame(3)->files)
      if (file.kind == ManifestFileKind::kCollider) {
        colliders.push_back(file.path + " " + file.object + " " + file.format);
        FileDigest digest;
        ASSERT_TRUE(DigestFile(dir_ / file.path, &digest).ok()) << file.path;
        EXPECT_EQ(digest.crc32, file.crc32) << file.path;
      }
    EXPECT_THAT(colliders, ::testing::ElementsAre("frame_0003_floor.ply floor ply", "frame_0003_pusher.ply pusher ply"));
    ExportManifest on_disk;
    ASSERT_TRUE(ReadManifest(exporter.manifest_path(), &on_disk).ok());
    EXPECT_EQ(on_disk.colliders, base.colliders);
    EXPECT_EQ(on_disk.objects, base.objects);
  }
  // A missing collider file: the frame is not there; the same run without colliders is another run.
  fs::remove(dir_ / "frame_0003_pusher.ply");
  FrameExporter again;
  ASSERT_TRUE(again.Open(settings_, base).ok());
  EXPECT_FALSE(again.HasFrame(3));
  settings_.colliders = false;  // not asked for: not needed
  FrameExporter particles_and_meshes;
  ASSERT_TRUE(particles_and_meshes.Open(settings_, base).ok());
  EXPECT_TRUE(particles_and_meshes.HasFrame(3));
  FrameExporter other;
  EXPECT_EQ(other.Open(settings_, Base()).code(), StatusCode::kFailedPrecondition);
}

}  // namespace
}  // namespace mpm
