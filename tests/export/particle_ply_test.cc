// Particle PLY: exact header bytes, bit-exact round trips of awkward floats with every set of
// attributes, exact file sizes, and clear errors on truncated, foreign or corrupted files.
#include "export/particle_ply.h"
#include "support/test_files.h"

#include <sys/stat.h>
#include <unistd.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace mpm {
namespace {

using test::ReadBytes;

namespace fs = std::filesystem;
using ::testing::HasSubstr;

void WriteBytes(const fs::path& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// Every entry of `folder` whose name contains ".tmp-".
std::vector<std::string> TempFiles(const fs::path& folder) {
  std::vector<std::string> found;
  for (const auto& entry : fs::directory_iterator(folder)) {
    const std::string name = entry.path().filename().string();
    if (name.find(".tmp-") != std::string::npos) found.push_back(name);
  }
  return found;
}

class ParticlePlyTest : public ::testing::Test {
 protected:

  test::TestDir dir_holder_{"particle_ply"};
  const fs::path dir_ = dir_holder_.path();
};

float FromBits(std::uint32_t bits) { return std::bit_cast<float>(bits); }

// N particles: awkward values first (signed zeros, denormals, tiny, huge, infinities, NaNs
// with payloads), then random bit patterns and ordinary coordinates.
struct Particles {
  std::vector<float> positions, velocities;
  std::vector<std::uint16_t> material, object;
};

Particles MakeParticles(std::size_t n, unsigned seed) {
  const std::vector<float> special = {
      -0.0f, 0.0f, std::numeric_limits<float>::denorm_min(), -std::numeric_limits<float>::denorm_min(),
      FromBits(0x007fffff), 1e-30f, -1e-30f, std::numeric_limits<float>::max(),
      std::numeric_limits<float>::lowest(), std::numeric_limits<float>::min(),
      std::numeric_limits<float>::infinity(), -std::numeric_limits<float>::infinity(),
      FromBits(0x7fc00001), FromBits(0xffa00005), 0.1f, 1.0f / 3.0f};
  std::mt19937 random(seed);
  std::uniform_real_distribution<float> coordinate(-2, 2);
  Particles p;
  for (std::size_t i = 0; i < 3 * n; ++i) {
    const float v = i < special.size() ? special[i]
                    : i % 2 == 0       ? FromBits(static_cast<std::uint32_t>(random()))
                                       : coordinate(random);
    p.positions.push_back(v);
    p.velocities.push_back(i < special.size() ? special[special.size() - 1 - i] : coordinate(random));
  }
  for (std::size_t i = 0; i < n; ++i) {
    p.material.push_back(i == 0 ? 65535 : static_cast<std::uint16_t>(random()));
    p.object.push_back(static_cast<std::uint16_t>(i % 300));
  }
  return p;
}

template <typename T>
bool SameBits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

TEST_F(ParticlePlyTest, HeaderAndBytesOfTwoParticlesAreExact) {
  const std::vector<float> x = {1, 2, 3, -0.0f, 0.5f, 1e-30f};
  const std::vector<float> v = {4, 5, 6, 7, 8, 9};
  const std::vector<std::uint16_t> m = {1, 0x0203};
  const std::vector<std::uint16_t> o = {0x0405, 6};
  const ParticleFrameView all{x, v, m, o};
  EXPECT_EQ(ParticlePlyHeader(all),
            "ply\n"
            "format binary_little_endian 1.0\n"
            "element vertex 2\n"
            "property float x\n"
            "property float y\n"
            "property float z\n"
            "property float vx\n"
            "property float vy\n"
            "property float vz\n"
            "property ushort material\n"
            "property ushort object\n"
            "end_header\n");
  EXPECT_EQ(ParticlePlyStride(all), 28u);
  EXPECT_EQ(ParticlePlyHeader(ParticleFrameView{x, {}, {}, {}}),
            "ply\nformat binary_little_endian 1.0\nelement vertex 2\n"
            "property float x\nproperty float y\nproperty float z\nend_header\n");
  EXPECT_EQ(ParticlePlyHeader(ParticleFrameView{x, {}, {}, o}),
            "ply\nformat binary_little_endian 1.0\nelement vertex 2\n"
            "property float x\nproperty float y\nproperty float z\n"
            "property ushort object\nend_header\n");

  // The whole file: header, then x y z vx vy vz material object per particle, little-endian.
  std::string expected = ParticlePlyHeader(all);
  auto put = [&](const void* p, std::size_t n) { expected.append(static_cast<const char*>(p), n); };
  for (int i = 0; i < 2; ++i) {
    put(&x[3 * i], 12);
    put(&v[3 * i], 12);
    const unsigned char mb[2] = {static_cast<unsigned char>(m[i] & 0xff), static_cast<unsigned char>(m[i] >> 8)};
    const unsigned char ob[2] = {static_cast<unsigned char>(o[i] & 0xff), static_cast<unsigned char>(o[i] >> 8)};
    put(mb, 2);
    put(ob, 2);
  }
  // 1.0f is 00 00 80 3f on disk.
  EXPECT_EQ(expected.substr(ParticlePlyHeader(all).size(), 4), std::string("\x00\x00\x80\x3f", 4));

  const fs::path path = dir_ / "frame_0000_particles.ply";
  FileDigest digest;
  ASSERT_TRUE(WriteParticlePly(path, all, &digest).ok());
  EXPECT_EQ(ReadBytes(path), expected);
  EXPECT_EQ(digest.bytes, expected.size());
  EXPECT_EQ(digest.crc32, Crc32(0, expected));
  std::string encoded;
  ASSERT_TRUE(EncodeParticlePly(all, &encoded).ok());
  EXPECT_EQ(encoded, expected);
}

TEST_F(ParticlePlyTest, RoundTripIsBitExactWithEveryAttributeSet) {
  constexpr std::size_t kN = 50'000;  // several 1 MiB write pieces with all attributes
  const Particles p = MakeParticles(kN, 11);
  for (int mask = 0; mask < 8; ++mask) {
    SCOPED_TRACE("attributes mask " + std::to_string(mask));
    ParticleFrameView view{p.positions, {}, {}, {}};
    if (mask & 1) view.velocities = p.velocities;
    if (mask & 2) view.material = p.material;
    if (mask & 4) view.object = p.object;
    const fs::path path = dir_ / ("mask" + std::to_string(mask) + ".ply");
    ASSERT_TRUE(WriteParticlePly(path, view).ok());
    EXPECT_EQ(fs::file_size(path), ParticlePlyHeader(view).size() + kN * ParticlePlyStride(view));
    EXPECT_EQ(ParticlePlyStride(view), 12u + (mask & 1 ? 12 : 0) + (mask & 2 ? 2 : 0) + (mask & 4 ? 2 : 0));

    ParticleFrame back;
    const Status s = ReadParticlePly(path, &back);
    ASSERT_TRUE(s.ok()) << s.ToString();
    EXPECT_EQ(back.size(), kN);
    EXPECT_TRUE(SameBits(back.positions, p.positions));
    EXPECT_TRUE(SameBits(back.velocities, mask & 1 ? p.velocities : std::vector<float>()));
    EXPECT_TRUE(SameBits(back.material, mask & 2 ? p.material : std::vector<std::uint16_t>()));
    EXPECT_TRUE(SameBits(back.object, mask & 4 ? p.object : std::vector<std::uint16_t>()));

    // The same from bytes in memory.
    ParticleFrame decoded;
    ASSERT_TRUE(DecodeParticlePly(ReadBytes(path), "bytes", &decoded).ok());
    EXPECT_TRUE(SameBits(decoded.positions, p.positions));
    EXPECT_TRUE(SameBits(decoded.object, back.object));
  }
  // The awkward values really are in there.
  EXPECT_TRUE(std::signbit(p.positions[0]) && p.positions[0] == 0);
  EXPECT_TRUE(std::isnan(p.positions[12]));
}

TEST_F(ParticlePlyTest, NoParticlesGiveAHeaderOnlyFile) {
  const fs::path path = dir_ / "empty.ply";
  ASSERT_TRUE(WriteParticlePly(path, ParticleFrameView{}).ok());
  EXPECT_EQ(ReadBytes(path), "ply\nformat binary_little_endian 1.0\nelement vertex 0\n"
                             "property float x\nproperty float y\nproperty float z\nend_header\n");
  ParticleFrame back;
  back.positions = {1, 2, 3};
  ASSERT_TRUE(ReadParticlePly(path, &back).ok());
  EXPECT_EQ(back.size(), 0u);
  EXPECT_TRUE(back.positions.empty());
}

TEST_F(ParticlePlyTest, CommentsInTheHeaderAreSkipped) {
  const std::vector<float> x = {1, 2, 3};
  std::string bytes;
  ASSERT_TRUE(EncodeParticlePly(ParticleFrameView{x, {}, {}, {}}, &bytes).ok());
  bytes.insert(bytes.find("element"), "comment made by hand\n");
  bytes.insert(bytes.find("end_header"), "comment frame 3\n");
  ParticleFrame back;
  const Status s = DecodeParticlePly(bytes, "commented.ply", &back);
  ASSERT_TRUE(s.ok()) << s.ToString();
  EXPECT_EQ(back.positions, x);
}

TEST_F(ParticlePlyTest, TruncatedAndOverlongFilesAreDataLoss) {
  const Particles p = MakeParticles(10, 2);
  const ParticleFrameView view{p.positions, p.velocities, {}, p.object};
  std::string bytes;
  ASSERT_TRUE(EncodeParticlePly(view, &bytes).ok());
  const std::size_t header = ParticlePlyHeader(view).size();
  ParticleFrame back;

  const fs::path path = dir_ / "cut.ply";
  WriteBytes(path, bytes.substr(0, bytes.size() - 1));
  Status s = ReadParticlePly(path, &back);
  EXPECT_EQ(s.code(), StatusCode::kDataLoss);
  EXPECT_THAT(s.message(), HasSubstr(path.string()));
  EXPECT_THAT(s.message(), HasSubstr("truncated"));
  EXPECT_THAT(s.message(), HasSubstr("10 particles of 26 bytes"));
  EXPECT_THAT(s.message(), HasSubstr("it is " + std::to_string(bytes.size() - 1)));
  EXPECT_TRUE(back.positions.empty());

  WriteBytes(path, bytes + "x");
  s = ReadParticlePly(path, &back);
  EXPECT_EQ(s.code(), StatusCode::kDataLoss);
  EXPECT_THAT(s.message(), HasSubstr("trailing bytes"));

  // Cut inside the header: no end_header.
  s = DecodeParticlePly(bytes.substr(0, header - 3), "cut.ply", &back);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr("cut.ply: truncated header (no end_header)"));
  s = DecodeParticlePly("", "empty.ply", &back);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr("not a PLY file"));

  // A count the file is far too small for (no allocation of it).
  std::string huge = bytes;
  huge.replace(huge.find("vertex 10"), 9, "vertex 999999999999999999");
  s = DecodeParticlePly(huge, "huge.ply", &back);
  EXPECT_EQ(s.code(), StatusCode::kDataLoss);
  EXPECT_THAT(s.message(), HasSubstr("truncated"));
}

TEST_F(ParticlePlyTest, ForeignOrCorruptedHeadersNameTheLine) {
  const std::vector<float> x = {1, 2, 3};
  std::string good;
  ASSERT_TRUE(EncodeParticlePly(ParticleFrameView{x, x, {}, {}}, &good).ok());
  auto error = [&](const std::string& from, const std::string& to) {
    std::string bytes = good;
    const std::size_t at = bytes.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    bytes.replace(at, from.size(), to);
    ParticleFrame back;
    const Status s = DecodeParticlePly(bytes, "bad.ply", &back);
    EXPECT_EQ(s.code(), StatusCode::kInvalidArgument) << from << " -> " << to;
    return s.message();
  };
  EXPECT_THAT(error("ply\n", "plx\n"), HasSubstr("bad.ply: not a PLY file"));
  EXPECT_THAT(error("binary_little_endian 1.0", "ascii 1.0"),
              HasSubstr("bad.ply: line 2: unsupported format \"format ascii 1.0\""));
  EXPECT_THAT(error("binary_little_endian", "binary_big_endian"), HasSubstr("line 2: unsupported format"));
  EXPECT_THAT(error("vertex 1", "vertex -1"), HasSubstr("line 3: bad vertex count \"-1\""));
  EXPECT_THAT(error("vertex 1", "vertex 1x"), HasSubstr("line 3: bad vertex count"));
  // Found by tests/fuzz/particle_ply_fuzz (corpus/particle_ply/leading_zero): "01" was read as 1,
  // a header WriteParticlePly never writes.
  EXPECT_THAT(error("vertex 1", "vertex 01"), HasSubstr("line 3: bad vertex count \"01\""));
  EXPECT_THAT(error("element vertex", "element face"), HasSubstr("line 3: expected \"element vertex <count>\""));
  EXPECT_THAT(error("float x", "double x"),
              HasSubstr("line 4: expected \"property float x\", got \"property double x\""));
  EXPECT_THAT(error("float y", "float z"), HasSubstr("line 5: expected \"property float y\""));
  EXPECT_THAT(error("property float vy\n", ""), HasSubstr("velocity needs all of vx, vy and vz"));
  EXPECT_THAT(error("property float vx\n", "property uchar red\n"),
              HasSubstr("line 7: unexpected \"property uchar red\""));
  EXPECT_THAT(error("end_header", "element face 0\nend_header"),
              HasSubstr("line 10: unexpected \"element face 0\": only one element"));
  // Out of order: velocity after material.
  EXPECT_THAT(error("property float vx\n", "property ushort material\nproperty float vx\n"),
              HasSubstr("line 8: unexpected \"property float vx\""));
  EXPECT_THAT(error("end_header\n", "end_header\r\n"), HasSubstr("unexpected \"end_header?\""));

  std::string no_end(70'000, 'c');
  no_end = "ply\nformat binary_little_endian 1.0\ncomment " + no_end;
  ParticleFrame back;
  EXPECT_THAT(DecodeParticlePly(no_end, "long.ply", &back).message(),
              HasSubstr("no end_header in the first 65536 bytes"));

  // A PLY file of another kind: a mesh written by assimp-style exporters.
  const fs::path path = dir_ / "mesh.ply";
  WriteBytes(path, "ply\nformat binary_little_endian 1.0\nelement vertex 0\nproperty float x\n"
                   "property float y\nproperty float z\nproperty float nx\nelement face 0\n"
                   "property list uchar int vertex_index\nend_header\n");
  const Status s = ReadParticlePly(path, &back);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr(path.string() + ": line 7: unexpected \"property float nx\""));
  EXPECT_EQ(ReadParticlePly(dir_ / "missing.ply", &back).code(), StatusCode::kNotFound);
}

TEST_F(ParticlePlyTest, InconsistentArraysAreRefusedAndNothingIsWritten) {
  const std::vector<float> x = {1, 2, 3, 4, 5, 6};
  const std::vector<float> v = {1, 2, 3};
  const std::vector<std::uint16_t> ids = {1, 2, 3};
  const fs::path path = dir_ / "bad.ply";
  Status s = WriteParticlePly(path, ParticleFrameView{x, v, {}, {}});
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr("velocities: 3 values for 2 particles (expected 6 or none)"));
  EXPECT_THAT(s.message(), HasSubstr(path.string()));
  s = WriteParticlePly(path, ParticleFrameView{x, {}, ids, {}});
  EXPECT_THAT(s.message(), HasSubstr("material ids: 3 values for 2 particles"));
  s = WriteParticlePly(path, ParticleFrameView{x, {}, {}, ids});
  EXPECT_THAT(s.message(), HasSubstr("object ids: 3 values for 2 particles"));
  s = WriteParticlePly(path, ParticleFrameView{std::span(x).first(4), {}, {}, {}});
  EXPECT_THAT(s.message(), HasSubstr("4 floats is not a multiple of 3"));
  EXPECT_FALSE(fs::exists(path));
  EXPECT_TRUE(fs::is_empty(dir_));
}

TEST_F(ParticlePlyTest, UnwritableTargetsNameThePathAndLeaveNoTemporaryFile) {
  const std::vector<float> x = {1, 2, 3};
  const ParticleFrameView view{x, {}, {}, {}};
  // A folder that does not exist.
  const fs::path missing = dir_ / "no_such_folder" / "frame_0000_particles.ply";
  Status s = WriteParticlePly(missing, view);
  EXPECT_EQ(s.code(), StatusCode::kNotFound);
  EXPECT_THAT(s.message(), HasSubstr("cannot write " + missing.string()));
  EXPECT_THAT(s.message(), HasSubstr("No such file or directory"));
  // The target is a folder: the rename fails after the data was written; the temporary goes.
  fs::create_directory(dir_ / "taken.ply");
  s = WriteParticlePly(dir_ / "taken.ply", view);
  EXPECT_FALSE(s.ok());
  EXPECT_THAT(s.message(), HasSubstr((dir_ / "taken.ply").string()));
  EXPECT_THAT(s.message(), HasSubstr("rename"));
  EXPECT_TRUE(TempFiles(dir_).empty());
  // A read-only folder (root may write anyway: then only check that the write worked).
  const fs::path locked = dir_ / "locked";
  fs::create_directory(locked);
  fs::permissions(locked, fs::perms::owner_read | fs::perms::owner_exec);
  s = WriteParticlePly(locked / "p.ply", view);
  if (::geteuid() != 0) {
    EXPECT_EQ(s.code(), StatusCode::kFailedPrecondition);
    EXPECT_THAT(s.message(), HasSubstr((locked / "p.ply").string()));
    EXPECT_THAT(s.message(), HasSubstr("Permission denied"));
  } else {
    EXPECT_TRUE(s.ok());
  }
  EXPECT_TRUE(TempFiles(locked).empty());
  fs::permissions(locked, fs::perms::owner_all);
}

TEST_F(ParticlePlyTest, ReplacesAnExistingFileWhole) {
  const Particles big = MakeParticles(1000, 4);
  const std::vector<float> small = {1, 2, 3};
  const fs::path path = dir_ / "frame.ply";
  ASSERT_TRUE(WriteParticlePly(path, ParticleFrameView{big.positions, big.velocities, {}, {}}).ok());
  ASSERT_TRUE(WriteParticlePly(path, ParticleFrameView{small, {}, {}, {}}).ok());
  ParticleFrame back;
  ASSERT_TRUE(ReadParticlePly(path, &back).ok());
  EXPECT_EQ(back.positions, small);
  EXPECT_TRUE(back.velocities.empty());
  EXPECT_TRUE(TempFiles(dir_).empty());
}

}  // namespace
}  // namespace mpm
