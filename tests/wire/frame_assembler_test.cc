// FrameAssembler: header, data chunks and end make a verified, decoded frame; DATA_LOSS for a
// CRC-32 mismatch, more data than announced and a short frame; INTERNAL for pieces out of
// order; the next frame may begin after any of these; a huge announced size costs nothing.
#include "wire/frame_assembler.h"

#include <cstdint>
#include <string>
#include <string_view>

#include <gtest/gtest.h>

#include "support/test_frames.h"
#include "wire/frame_codec.h"

namespace mpm {
namespace {

using test::ExpectSameFrame;
using test::MakeFrame;

class FrameAssemblerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    frame_ = MakeFrame(10, 1);
    frame_.material.clear();  // not sent: the decoded frame has none
    frame_.object.clear();
    FrameContentSpec spec;
    spec.velocity = spec.meshes = true;
    ASSERT_TRUE(EncodeFrame(frame_, spec, Eigen::Vector3d::Ones(), &encoded_).ok());
    encoded_.header.object_names = {"blob"};
    encoded_.header.object_materials = {"fluid"};
    ASSERT_GT(encoded_.bytes.size(), 300u);
  }
  FrameEnd End() const { return {frame_.index, encoded_.crc32, encoded_.header.total_bytes}; }
  // Feeds the encoded frame's data in chunks of `chunk` bytes.
  void Feed(FrameAssembler* a, std::size_t chunk) const {
    for (std::size_t off = 0; off < encoded_.bytes.size(); off += chunk)
      ASSERT_TRUE(a->Append(std::string_view(encoded_.bytes).substr(off, chunk)).ok());
  }

  Frame frame_;
  EncodedFrame encoded_;
};

TEST_F(FrameAssemblerTest, ChunksMakeTheFrame) {
  FrameAssembler a;
  EXPECT_FALSE(a.in_frame());
  for (int round = 0; round < 2; ++round) {  // a second frame on the same assembler
    ASSERT_TRUE(a.Begin(encoded_.header).ok());
    EXPECT_TRUE(a.in_frame());
    Feed(&a, 100);
    Frame back;
    const Status s = a.End(End(), &back);
    ASSERT_TRUE(s.ok()) << s.ToString();
    EXPECT_FALSE(a.in_frame());
    ExpectSameFrame(back, frame_);
    EXPECT_EQ(a.header(), encoded_.header);
    EXPECT_TRUE(a.data() == encoded_.bytes);
  }
}

TEST_F(FrameAssemblerTest, CrcMismatchIsDataLoss) {
  FrameAssembler a;
  ASSERT_TRUE(a.Begin(encoded_.header).ok());
  std::string bytes = encoded_.bytes;
  bytes[123] ^= 1;
  ASSERT_TRUE(a.Append(bytes).ok());
  Frame back;
  Status s = a.End(End(), &back);
  EXPECT_EQ(s.code(), StatusCode::kDataLoss);
  EXPECT_EQ(s.message(), "frame 7: CRC-32 mismatch");
  EXPECT_FALSE(a.in_frame());
  // The right bytes with a wrong FrameEnd checksum, too.
  ASSERT_TRUE(a.Begin(encoded_.header).ok());
  Feed(&a, 1000);
  FrameEnd end = End();
  end.crc32 ^= 0x80000000u;
  EXPECT_EQ(a.End(end, &back).code(), StatusCode::kDataLoss);
}

TEST_F(FrameAssemblerTest, SizeMismatchesAreDataLoss) {
  FrameAssembler a;
  Frame back;
  // More data than the header announced.
  ASSERT_TRUE(a.Begin(encoded_.header).ok());
  Feed(&a, 64);
  Status s = a.Append("x");
  EXPECT_EQ(s.code(), StatusCode::kDataLoss);
  EXPECT_EQ(s.message(), "frame 7: more data than announced");
  EXPECT_TRUE(a.data() == encoded_.bytes);  // the extra byte was not taken
  ASSERT_TRUE(a.End(End(), &back).ok());
  // A chunk lost.
  ASSERT_TRUE(a.Begin(encoded_.header).ok());
  ASSERT_TRUE(a.Append(std::string_view(encoded_.bytes).substr(100)).ok());
  s = a.End(End(), &back);
  EXPECT_EQ(s.code(), StatusCode::kDataLoss);
  EXPECT_EQ(s.message(), "frame 7: got " + std::to_string(encoded_.bytes.size() - 100) + " bytes of " +
                             std::to_string(encoded_.bytes.size()));
  // An end that announces another size than the header.
  ASSERT_TRUE(a.Begin(encoded_.header).ok());
  Feed(&a, 4096);
  FrameEnd end = End();
  end.total_bytes += 4;
  EXPECT_EQ(a.End(end, &back).code(), StatusCode::kDataLoss);
}

TEST_F(FrameAssemblerTest, PiecesOutOfOrderAreInternal) {
  FrameAssembler a;
  Frame back;
  Status s = a.Append("abc");
  EXPECT_EQ(s.code(), StatusCode::kInternal);
  EXPECT_EQ(s.message(), "frame data before a header");
  s = a.End(End(), &back);
  EXPECT_EQ(s.code(), StatusCode::kInternal);
  EXPECT_EQ(s.message(), "frame end before a header");
  ASSERT_TRUE(a.Begin(encoded_.header).ok());
  s = a.Begin(encoded_.header);
  EXPECT_EQ(s.code(), StatusCode::kInternal);
  EXPECT_EQ(s.message(), "frame header before the previous frame's end");
  // The frame that had begun is still whole.
  Feed(&a, 7);
  ASSERT_TRUE(a.End(End(), &back).ok());
  ExpectSameFrame(back, frame_);
}

// Found by tests/fuzz/frame_fuzz (corpus/frame/huge_total_bytes): Begin reserved total_bytes
// up front, so a 40-byte header announcing 2^62 or 2^40 bytes threw std::length_error or
// std::bad_alloc out of Begin (mpmctl ended in std::terminate).
TEST_F(FrameAssemblerTest, AHugeAnnouncedSizeAllocatesNothingAheadOfTheData) {
  for (const std::uint64_t total : {std::uint64_t(1) << 62, std::uint64_t(1) << 40}) {
    FrameAssembler a;
    FrameHeader header = encoded_.header;
    header.total_bytes = total;
    ASSERT_TRUE(a.Begin(header).ok());
    EXPECT_LE(a.data().capacity(), std::size_t(64) << 20);
    Feed(&a, 512);
    Frame back;
    const Status s = a.End(End(), &back);
    EXPECT_EQ(s.code(), StatusCode::kDataLoss) << s.ToString();
  }
}

TEST_F(FrameAssemblerTest, DecodeErrorsAfterTheChecksPass) {
  FrameAssembler a;
  FrameHeader header = encoded_.header;
  header.object_names.clear();  // the mesh's object unknown
  ASSERT_TRUE(a.Begin(header).ok());
  Feed(&a, 512);
  Frame back;
  const Status s = a.End(End(), &back);
  EXPECT_EQ(s.code(), StatusCode::kDataLoss);
  EXPECT_EQ(s.message(), "frame 7: mesh section of unknown object 0");
}

}  // namespace
}  // namespace mpm
