// Encode -> decode gives the frame back: every section kind bit for bit (float32 positions,
// velocities, material and object ids, meshes with vertices, normals and triangles per
// object and per collider), uint16 positions within half a quantisation step (exact on the lattice), empty
// frames, and frames planned and copied in runs of odd sizes, assembled from chunks.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "base/checksum.h"
#include "support/test_frames.h"
#include "wire/frame_assembler.h"
#include "wire/frame_codec.h"

namespace mpm {
namespace {

using test::ExpectSameFrame;
using test::MakeFrame;

FrameContentSpec Everything(PositionEncoding encoding = PositionEncoding::kFloat32) {
  FrameContentSpec spec;
  spec.velocity = spec.material = spec.object = spec.meshes = spec.colliders = true;
  spec.encoding = encoding;
  return spec;
}

// The service's part of a header: one name and material per object, a name per collider.
void NameObjects(const Frame& f, FrameHeader* header) {
  for (std::size_t o = 0; o < f.meshes.size(); ++o) {
    header->object_names.push_back("object " + std::to_string(o));
    header->object_materials.push_back("fluid");
  }
  for (std::size_t c = 0; c < f.collider_meshes.size(); ++c)
    header->collider_names.push_back("collider " + std::to_string(c));
}

// A frame's collider surfaces: a triangle, nothing (a plane outside the domain), a quad.
void AddColliders(Frame* f) {
  f->collider_meshes.resize(3);
  f->collider_meshes[0].vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  f->collider_meshes[0].normals.assign(3, Eigen::Vector3f(0, 0, 1));
  f->collider_meshes[0].triangles = {{0, 1, 2}};
  f->collider_meshes[2].vertices = {{0, 0.5f, 0}, {1, 0.5f, 0}, {1, 0.5f, 1}, {0, 0.5f, 1}};
  f->collider_meshes[2].normals.assign(4, Eigen::Vector3f(0, -1, 0));
  f->collider_meshes[2].triangles = {{0, 1, 2}, {0, 2, 3}};
}

// EncodeFrame, then DecodeFrame of its header (objects named) and bytes.
Frame RoundTrip(const Frame& f, const FrameContentSpec& spec, const Eigen::Vector3d& extent) {
  EncodedFrame e;
  EXPECT_TRUE(EncodeFrame(f, spec, extent, &e).ok());
  NameObjects(f, &e.header);
  Frame back;
  const Status s = DecodeFrame(e.header, e.bytes, &back);
  EXPECT_TRUE(s.ok()) << s.ToString();
  return back;
}

TEST(FrameRoundTripTest, EverySectionKindComesBackBitForBit) {
  Frame f = MakeFrame(100, 3);
  f.positions[0] = -0.0f;  // bits, not values: -0 stays -0
  f.velocities[5] = std::nanf("");
  f.material[7] = 65535;
  f.object[9] = 65535;
  f.meshes[1].triangles.push_back({4, 3, 2});
  const Frame back = RoundTrip(f, Everything(), Eigen::Vector3d(1, 0.5, 1));
  ExpectSameFrame(back, f);
  EXPECT_TRUE(std::signbit(back.positions[0]));
  EXPECT_TRUE(std::isnan(back.velocities[5]));
  ASSERT_EQ(back.meshes.size(), 3u);
  EXPECT_EQ(back.meshes[1].triangles.size(), 3u);
  EXPECT_EQ(back.meshes[2].vertices.size(), 6u);
}

TEST(FrameRoundTripTest, OnlyWhatWasAskedComesBack) {
  const Frame f = MakeFrame(20, 2);
  FrameContentSpec spec;
  spec.material = true;
  const Frame back = RoundTrip(f, spec, Eigen::Vector3d::Ones());
  EXPECT_EQ(back.positions, f.positions);
  EXPECT_EQ(back.material, f.material);
  EXPECT_TRUE(back.velocities.empty());
  EXPECT_TRUE(back.object.empty());
  EXPECT_TRUE(back.meshes.empty());  // no meshes asked: none, not empty ones
  spec = {};
  spec.particles = false;
  spec.meshes = true;
  Frame meshes_only = f;
  meshes_only.positions.clear();
  meshes_only.velocities.clear();
  meshes_only.material.clear();
  meshes_only.object.clear();
  ExpectSameFrame(RoundTrip(f, spec, Eigen::Vector3d::Ones()), meshes_only);
}

TEST(FrameRoundTripTest, Uint16PositionsWithinHalfAStepAndExactOnTheLattice) {
  Frame f = MakeFrame(5000, 1);
  const Eigen::Vector3d extent(1, 0.5, 1);
  const Eigen::Vector3d scale = extent / 65535.0;  // what the header carries
  // Particles 0..99 on the lattice: x = float(q * scale), q = 0, 655, ..., 64845, and 65535.
  for (int p = 0; p < 100; ++p)
    for (int a = 0; a < 3; ++a) {
      const int q = p == 99 ? 65535 : p * 655;
      f.positions[3 * p + a] = DequantizeCoordinate(static_cast<std::uint16_t>(q), scale[a]);
    }
  const Frame back = RoundTrip(f, Everything(PositionEncoding::kUint16), extent);
  ASSERT_EQ(back.positions.size(), f.positions.size());
  for (std::size_t i = 0; i < 300; ++i) ASSERT_EQ(back.positions[i], f.positions[i]) << "coordinate " << i;
  for (std::size_t i = 0; i < f.positions.size(); ++i) {
    const double e = extent[i % 3];
    // Half a step (extent / 131070) plus the float32 rounding of q * scale (half an ulp <= e / 2^24).
    ASSERT_LE(std::abs(double(back.positions[i]) - f.positions[i]), e / 131070 + std::ldexp(e, -24))
        << "coordinate " << i;
  }
  // Everything else is exact.
  Frame rest = back;
  rest.positions = f.positions;
  ExpectSameFrame(rest, f);
}

TEST(FrameRoundTripTest, EmptyFrames) {
  Frame none;  // no particles, no meshes
  none.index = 3;
  none.time = 0.025;
  FrameContentSpec particles = Everything();
  particles.meshes = false;
  ExpectSameFrame(RoundTrip(none, particles, Eigen::Vector3d::Ones()), none);
  particles.encoding = PositionEncoding::kUint16;
  ExpectSameFrame(RoundTrip(none, particles, Eigen::Vector3d::Ones()), none);

  Frame hollow = none;  // two objects without a surface this frame
  hollow.meshes.resize(2);
  EncodedFrame e;
  ASSERT_TRUE(EncodeFrame(hollow, Everything(), Eigen::Vector3d::Ones(), &e).ok());
  EXPECT_EQ(e.header.sections.size(), 1u + 3 + 3 * 2);
  EXPECT_EQ(e.header.total_bytes, 0u);
  EXPECT_EQ(e.crc32, 0u);
  const Frame back = RoundTrip(hollow, Everything(), Eigen::Vector3d::Ones());
  ExpectSameFrame(back, hollow);
  EXPECT_EQ(back.meshes.size(), 2u);
}

TEST(FrameRoundTripTest, ColliderSurfacesComeBackInTheirOwnSections) {
  Frame f = MakeFrame(10, 2);
  AddColliders(&f);
  f.ComputeChecksums();
  EncodedFrame e;
  FramePieces pieces;
  ASSERT_TRUE(PlanFrame(f, Everything(), Eigen::Vector3d::Ones(), &e, &pieces).ok());
  EXPECT_TRUE(e.crc32_known);  // the colliders' own CRC-32s combine too
  int collider_sections = 0;
  for (const SectionLayout& s : e.header.sections)
    if (s.kind >= SectionKind::kColliderVertices) {
      ++collider_sections;
      EXPECT_EQ(s.object, (collider_sections - 1) / 3);
    }
  EXPECT_EQ(collider_sections, 9);
  ExpectSameFrame(RoundTrip(f, Everything(), Eigen::Vector3d::Ones()), f);
  // Not asked for: none come; asked for particles and colliders only: those.
  FrameContentSpec spec = Everything();
  spec.colliders = false;
  Frame no_colliders = f;
  no_colliders.collider_meshes.clear();
  ExpectSameFrame(RoundTrip(f, spec, Eigen::Vector3d::Ones()), no_colliders);
  spec.colliders = true;
  spec.meshes = false;
  Frame no_meshes = f;
  no_meshes.meshes.clear();
  ExpectSameFrame(RoundTrip(f, spec, Eigen::Vector3d::Ones()), no_meshes);
  spec = {};
  spec.colliders = true;
  // A frame without colliders asked for them: no error, no sections.
  ASSERT_TRUE(EncodeFrame(MakeFrame(10, 0), spec, Eigen::Vector3d::Ones(), &e).ok());
  EXPECT_EQ(e.header.sections.size(), 1u);
  // A collider section beyond the header's names is DATA_LOSS.
  ASSERT_TRUE(EncodeFrame(f, Everything(), Eigen::Vector3d::Ones(), &e).ok());
  NameObjects(f, &e.header);
  e.header.collider_names.pop_back();
  Frame back;
  const Status s = DecodeFrame(e.header, e.bytes, &back);
  EXPECT_EQ(s.code(), StatusCode::kDataLoss);
  EXPECT_NE(s.message().find("unknown collider 2"), std::string::npos) << s.message();
}

TEST(FrameRoundTripTest, PlannedInOddRunsAndAssembledFromChunks) {
  Frame f = MakeFrame(3001, 2);
  AddColliders(&f);
  f.ComputeChecksums();  // the daemon's frames are: the CRC-32 then comes from the pieces
  const Eigen::Vector3d extent(1, 0.5, 1);
  for (PositionEncoding encoding : {PositionEncoding::kFloat32, PositionEncoding::kUint16}) {
    EncodedFrame encoded, planned;
    ASSERT_TRUE(EncodeFrame(f, Everything(encoding), extent, &encoded).ok());
    FramePieces pieces;
    ASSERT_TRUE(PlanFrame(f, Everything(encoding), extent, &planned, &pieces).ok());
    ASSERT_EQ(planned.header, encoded.header);
    NameObjects(f, &planned.header);
    const Frame want = RoundTrip(f, Everything(encoding), extent);
    for (std::size_t run : {std::size_t(1), std::size_t(3), std::size_t(13), std::size_t(65537)}) {
      FrameAssembler assembler;
      ASSERT_TRUE(assembler.Begin(planned.header).ok());
      std::string chunk;
      std::uint32_t crc = 0;
      for (std::uint64_t off = 0; off < planned.header.total_bytes; off += run) {
        chunk.resize(std::min<std::uint64_t>(run, planned.header.total_bytes - off));
        CopyFrameBytes(pieces, off, chunk.size(), chunk.data());
        crc = Crc32(crc, chunk);
        ASSERT_TRUE(assembler.Append(chunk).ok());
      }
      EXPECT_TRUE(assembler.data() == encoded.bytes) << "runs of " << run << " bytes";
      EXPECT_EQ(crc, encoded.crc32);
      if (planned.crc32_known) {
        EXPECT_EQ(planned.crc32, encoded.crc32);
      }
      Frame back;
      const Status s = assembler.End({f.index, crc, planned.header.total_bytes}, &back);
      ASSERT_TRUE(s.ok()) << s.ToString();
      ExpectSameFrame(back, want);
    }
  }
}

}  // namespace
}  // namespace mpm
