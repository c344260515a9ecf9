// The viewer's binary frame message (client/cli/view_protocol.h) on a tiny frame: magic, header
// length, every array at a multiple of 4 (an odd count of uint16 object ids before float32
// mesh vertices), offsets that lead to the right bytes, and uint16 positions with their extent.
#include <cstring>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli/view_protocol.h"

namespace mpm {
namespace {

using Json = nlohmann::json;

// Appends `values` to `data` as a section of `kind`; returns its layout.
template <typename T>
SectionLayout Append(SectionKind kind, DType dtype, std::uint32_t components, int object,
                     const std::vector<T>& values, std::string* data) {
  SectionLayout s{kind, dtype, data->size(), values.size() * sizeof(T), values.size() / components,
                  components, object};
  data->append(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(T));
  return s;
}

template <typename T>
std::vector<T> Read(const std::string& message, std::size_t offset, std::size_t count) {
  std::vector<T> out(count);
  std::memcpy(out.data(), message.data() + offset, count * sizeof(T));
  return out;
}

TEST(ViewProtocolTest, FrameArraysAreFourAlignedAtTheOffsetsTheHeaderGives) {
  FrameHeader h;
  h.index = 7;
  h.time = 0.25;
  h.particle_count = 3;
  h.object_names = {"a", "b"};
  h.collider_names = {"wall"};
  std::string data;
  const std::vector<float> positions{0.1f, 0.2f, 0.3f, 0.4f, 0.5f, 0.6f, 0.7f, 0.8f, 0.9f};
  const std::vector<std::uint16_t> object{0, 1, 1};  // 6 bytes: the next array needs padding
  const std::vector<float> vertices{0, 0, 0, 1, 0, 0, 0, 1, 0};
  const std::vector<std::uint32_t> triangles{0, 1, 2};
  h.sections.push_back(Append(SectionKind::kPositions, DType::kFloat32, 3, -1, positions, &data));
  h.sections.push_back(Append(SectionKind::kObject, DType::kUint16, 1, -1, object, &data));
  h.sections.push_back(Append(SectionKind::kMeshVertices, DType::kFloat32, 3, 1, vertices, &data));
  h.sections.push_back(Append(SectionKind::kMeshTriangles, DType::kUint32, 3, 1, triangles, &data));
  h.sections.push_back(Append(SectionKind::kColliderVertices, DType::kFloat32, 3, 0, vertices, &data));
  h.total_bytes = data.size();
  v1::Session session;
  session.set_id("s-1");

  const std::string m = cli::view::EncodeFrameMessage(h, data, session, true);
  ASSERT_EQ(m.substr(0, 4), "MPMF");
  std::uint32_t length = 0;
  std::memcpy(&length, m.data() + 4, 4);
  EXPECT_EQ((8 + length) % 4, 0u);
  const Json j = Json::parse(m.substr(8, length));
  EXPECT_EQ(j["session"], "s-1");
  EXPECT_EQ(j["frame"], 7);
  EXPECT_EQ(j["time"], 0.25);
  EXPECT_TRUE(j["live"].get<bool>());
  EXPECT_EQ(j["particles"], 3);
  EXPECT_EQ(j["positions"]["encoding"], "float32");
  const std::size_t pos = j["positions"]["offset"], obj = j["object"]["offset"];
  EXPECT_EQ(pos, 8 + length);
  EXPECT_EQ(Read<float>(m, pos, 9), positions);
  EXPECT_EQ(Read<std::uint16_t>(m, obj, 3), object);
  ASSERT_EQ(j["meshes"].size(), 2u);
  const Json& mesh = j["meshes"][0];
  EXPECT_EQ(mesh["name"], "b");
  EXPECT_EQ(mesh["kind"], "object");
  EXPECT_EQ(mesh["index"], 1);
  const std::size_t v = mesh["vertices"]["offset"], t = mesh["indices"]["offset"];
  EXPECT_EQ(v % 4, 0u);
  EXPECT_EQ(v, obj + 8);  // 6 bytes of ids, padded to 8
  EXPECT_EQ(mesh["vertices"]["count"], 9);
  EXPECT_EQ(Read<float>(m, v, 9), vertices);
  EXPECT_EQ(Read<std::uint32_t>(m, t, 3), triangles);
  EXPECT_EQ(j["meshes"][1]["name"], "wall");
  EXPECT_EQ(j["meshes"][1]["kind"], "collider");
  EXPECT_EQ(Read<float>(m, j["meshes"][1]["vertices"]["offset"], 9), vertices);
  EXPECT_EQ(m.size() % 4, 0u);
}

TEST(ViewProtocolTest, Uint16PositionsCarryTheirExtent) {
  FrameHeader h;
  h.particle_count = 1;
  h.encoding = PositionEncoding::kUint16;
  h.quantization_scale = Eigen::Vector3d(2.0 / 65535, 1.0 / 65535, 0.5 / 65535);
  std::string data;
  h.sections.push_back(Append(SectionKind::kPositions, DType::kUint16, 3, -1,
                              std::vector<std::uint16_t>{65535, 0, 32768}, &data));
  const std::string m = cli::view::EncodeFrameMessage(h, data, v1::Session{}, false);
  std::uint32_t length = 0;
  std::memcpy(&length, m.data() + 4, 4);
  const Json j = Json::parse(m.substr(8, length));
  EXPECT_EQ(j["positions"]["encoding"], "uint16");
  EXPECT_NEAR(j["positions"]["extent"][0].get<double>(), 2, 1e-12);
  EXPECT_NEAR(j["positions"]["extent"][2].get<double>(), 0.5, 1e-12);
  EXPECT_EQ(Read<std::uint16_t>(m, j["positions"]["offset"], 3), (std::vector<std::uint16_t>{65535, 0, 32768}));
  EXPECT_FALSE(j.contains("object"));
}

TEST(ViewProtocolTest, SessionsMessageNamesTheNodesThatDidNotAnswer) {
  v1::ListSessionsResponse list;
  list.add_sessions()->set_id("s-n1-000000000001");
  list.add_unreachable_nodes("n2");
  const Json j = Json::parse(cli::view::SessionsMessage(list));
  EXPECT_EQ(j["sessions"].size(), 1u);
  EXPECT_EQ(j["sessions"][0]["id"], "s-n1-000000000001");
  EXPECT_EQ(j["unreachable_nodes"], Json::array({"n2"}));
  EXPECT_EQ(Json::parse(cli::view::SessionsMessage({}))["unreachable_nodes"], Json::array());
}

TEST(ViewProtocolTest, GatewayMessageSaysWhatTheWorkerSendsNext) {
  EXPECT_EQ(Json::parse(cli::view::GatewayMessage(true, false, 41, -1)),
            (Json{{"type", "gateway"}, {"following", true}, {"awaiting_ack", false}, {"last_sent", 41}, {"seek", -1}}));
  EXPECT_EQ(Json::parse(cli::view::GatewayMessage(false, true, -1, 0))["seek"], 0);
}

}  // namespace
}  // namespace mpm
