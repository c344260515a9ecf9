// What --data-dir keeps: frame files, checkpoints and session metadata survive a round trip
// bit for bit, a flipped or missing byte is caught, and an engine resumed from a checkpoint
// produces the same states, bit for bit, as an uninterrupted run.
#include "session/data_dir.h"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "core/solver.h"
#include "run/frame_builder.h"
#include "scene/scene_builder.h"
#include "session/blob.h"
#include "session/checkpoint.h"
#include "session/frame_file.h"
#include "support/test_scenes.h"

namespace mpm {
namespace {

namespace fs = std::filesystem;

fs::path TempDir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("mpm_data_dir_test_" + std::to_string(getpid()) + "_" + name);
  fs::remove_all(p);
  return p;
}

SceneSetup BuildSmallScene(bool meshing) {
  test::SceneSpec spec;
  spec.frames = 6;
  spec.boxes = {test::BoxSpec{"jelly", "elastic", 0.2, 0.3, 0.5, 0.5},
                test::BoxSpec{"water", "fluid", 0.2, 0.7, 0.4, 0.5}};
  spec.attributes = {v1::Output::VELOCITY, v1::Output::MATERIAL, v1::Output::OBJECT};
  spec.meshing = meshing;
  SceneSetup setup;
  std::vector<std::string> warnings;
  const Status s = BuildScene(test::MakeScene(spec), SceneBuildOptions{}, &setup, &warnings);
  EXPECT_TRUE(s.ok()) << s.ToString();
  return setup;
}

bool SameState(const State& a, const State& b) {
  const auto same = [](const auto& x, const auto& y) {
    return x.size() == y.size() && std::memcmp(x.data(), y.data(), x.size() * sizeof(x[0])) == 0;
  };
  const Particles &p = a.particles, &q = b.particles;
  return a.time == b.time && a.frame == b.frame && a.substep == b.substep && same(p.x, q.x) &&
         same(p.v, q.v) && same(p.c, q.c) && same(p.f, q.f) && same(p.jp, q.jp) && same(p.j, q.j) &&
         same(p.mass, q.mass) && same(p.vol0, q.vol0) && same(p.material, q.material) &&
         same(p.object, q.object) && same(p.id, q.id);
}

TEST(FrameFileTest, RoundTripIsExactAndCorruptionIsCaught) {
  SceneSetup scene = BuildSmallScene(/*meshing=*/true);
  FrameBuilder builder(scene);
  Frame frame;
  builder.Build(scene.state, &frame);
  ASSERT_EQ(frame.meshes.size(), 2u);
  ASSERT_FALSE(frame.meshes[0].triangles.empty());
  const std::string bytes = EncodeFrameFile(frame);
  Frame back;
  ASSERT_TRUE(DecodeFrameFile(bytes, "f", &back).ok());
  EXPECT_EQ(EncodeFrameFile(back), bytes);
  EXPECT_EQ(back.positions, frame.positions);
  EXPECT_EQ(back.meshes[1].triangles, frame.meshes[1].triangles);
  // Every single flipped byte (sampled) and every truncation is DATA_LOSS.
  for (std::size_t i = 0; i < bytes.size(); i += 1 + bytes.size() / 97) {
    std::string bad = bytes;
    bad[i] ^= 0x10;
    const Status s = DecodeFrameFile(bad, "frame 3", &back);
    EXPECT_EQ(s.code(), StatusCode::kDataLoss) << "byte " << i;
    EXPECT_NE(s.message().find("frame 3"), std::string::npos);
  }
  for (std::size_t n : {std::size_t(0), std::size_t(10), bytes.size() / 2, bytes.size() - 1})
    EXPECT_EQ(DecodeFrameFile(bytes.substr(0, n), "f", &back).code(), StatusCode::kDataLoss);
}

TEST(FrameFileTest, CollidersRoundTripAndFilesWithoutThemStillRead) {
  Frame frame;
  frame.index = 4;
  frame.positions = {0.1f, 0.2f, 0.3f};
  frame.collider_meshes.resize(2);
  frame.collider_meshes[1].vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  frame.collider_meshes[1].normals.assign(3, Eigen::Vector3f(0, 0, 1));
  frame.collider_meshes[1].triangles = {{0, 1, 2}};
  Frame back;
  ASSERT_TRUE(DecodeFrameFile(EncodeFrameFile(frame), "f", &back).ok());
  ASSERT_EQ(back.collider_meshes.size(), 2u);
  EXPECT_TRUE(back.collider_meshes[0].vertices.empty());
  EXPECT_EQ(back.collider_meshes[1].vertices, frame.collider_meshes[1].vertices);
  EXPECT_EQ(back.collider_meshes[1].normals, frame.collider_meshes[1].normals);
  EXPECT_EQ(back.collider_meshes[1].triangles, frame.collider_meshes[1].triangles);
  // A file written before colliders: the same fields up to the object meshes.
  BlobWriter w("MPMFRAME", 1);
  w.Put(frame.index);
  w.Put(frame.time);
  w.Put(frame.substeps);
  w.PutArray(frame.positions);
  for (int empty = 0; empty < 3; ++empty) w.PutArray(std::vector<float>{});
  w.Put<std::uint64_t>(0);  // object meshes
  ASSERT_TRUE(DecodeFrameFile(w.Finish(), "old", &back).ok());
  EXPECT_EQ(back.positions, frame.positions);
  EXPECT_TRUE(back.collider_meshes.empty());
}

TEST(CheckpointTest, ResumedRunEqualsUninterruptedRunBitForBit) {
  SceneSetup straight = BuildSmallScene(false);
  SceneSetup resumed = BuildSmallScene(false);
  Workspace ws;
  for (int f = 0; f < 3; ++f) ASSERT_TRUE(AdvanceFrame(resumed.model, &resumed.state, &ws).ok());
  // "Kill" after frame 3: only the checkpoint survives; a fresh workspace continues.
  const std::string bytes = EncodeCheckpoint(resumed.state);
  State restored;
  ASSERT_TRUE(DecodeCheckpoint(bytes, "ckpt", &restored).ok());
  EXPECT_TRUE(SameState(restored, resumed.state));
  Workspace fresh;
  for (int f = 3; f < 6; ++f) ASSERT_TRUE(AdvanceFrame(resumed.model, &restored, &fresh).ok());
  Workspace ws2;
  for (int f = 0; f < 6; ++f) ASSERT_TRUE(AdvanceFrame(straight.model, &straight.state, &ws2).ok());
  EXPECT_TRUE(SameState(restored, straight.state));
  std::string bad = bytes;
  bad[bytes.size() / 3] ^= 1;
  EXPECT_EQ(DecodeCheckpoint(bad, "ckpt", &restored).code(), StatusCode::kDataLoss);
}

TEST(DataDirTest, InfoFramesAndCheckpointsOnDisk) {
  const fs::path root = TempDir("disk");
  DataDir dir;
  ASSERT_TRUE(dir.Open(root).ok());
  SceneSetup scene = BuildSmallScene(false);
  SessionInfo info;
  info.id = "s-0123456789ab";
  info.owner = "alice";
  info.scene_name = "test";
  info.labels = {{"team", "fx"}};
  info.state = SessionState::kRunning;
  info.create_time = Clock::now();
  info.objects = DescribeObjects(scene);
  info.domain_extent = {1, 2, 3};
  info.progress.frames_total = 7;
  info.sequence = 42;
  ASSERT_TRUE(dir.WriteInfo(info).ok());
  ASSERT_TRUE(dir.WriteRequest(info.id, std::string("\0request\xff", 9)).ok());
  SessionInfo back;
  ASSERT_TRUE(dir.ReadInfo(info.id, &back).ok());
  EXPECT_EQ(back.owner, "alice");
  EXPECT_EQ(back.labels, info.labels);
  EXPECT_EQ(back.state, SessionState::kRunning);
  EXPECT_EQ(back.create_time, info.create_time);
  EXPECT_EQ(back.objects.size(), 2u);
  EXPECT_EQ(back.objects[1].material_model, "fluid");
  EXPECT_EQ(back.domain_extent, info.domain_extent);
  EXPECT_EQ(back.sequence, 42u);
  std::string request;
  ASSERT_TRUE(dir.ReadRequest(info.id, &request).ok());
  EXPECT_EQ(request, std::string("\0request\xff", 9));
  EXPECT_EQ(dir.ListSessions(), std::vector<std::string>{info.id});

  FrameBuilder builder(scene);
  Frame frame;
  builder.Build(scene.state, &frame);
  ASSERT_TRUE(dir.WriteFrame(info.id, frame).ok());
  ASSERT_TRUE(dir.HasFrame(info.id, 0));
  EXPECT_FALSE(dir.HasFrame(info.id, 1));
  Frame read;
  ASSERT_TRUE(dir.ReadFrame(info.id, 0, &read).ok());
  EXPECT_EQ(read.positions, frame.positions);
  EXPECT_EQ(dir.ReadFrame(info.id, 1, &read).code(), StatusCode::kNotFound);
  // A flipped byte on disk is caught and named.
  const fs::path file = root / "sessions" / info.id / "frames" / "000000.mpmf";
  {
    std::fstream f(file, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(100);
    f.put('\x5a');
  }
  const Status corrupt = dir.ReadFrame(info.id, 0, &read);
  EXPECT_EQ(corrupt.code(), StatusCode::kDataLoss);
  EXPECT_NE(corrupt.message().find("000000.mpmf"), std::string::npos);

  ASSERT_TRUE(dir.WriteCheckpoint(info.id, scene.state).ok());
  State state;
  ASSERT_TRUE(dir.ReadCheckpoint(info.id, &state).ok());
  EXPECT_TRUE(SameState(state, scene.state));
  EXPECT_GT(dir.SessionBytes(info.id), 1000u);
  // No temporary files remain.
  for (const auto& e : fs::recursive_directory_iterator(root))
    EXPECT_EQ(e.path().string().find(".tmp-"), std::string::npos) << e.path();
  dir.RemoveSession(info.id);
  EXPECT_TRUE(dir.ListSessions().empty());
  fs::remove_all(root);
}

}  // namespace
}  // namespace mpm
