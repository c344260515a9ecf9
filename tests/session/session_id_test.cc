// Session ids and nodes (session/session_id.h): the node an id names, exactly; old-style ids
// and other text name none; node ids are checked and made from host names.
#include "session/session_id.h"

#include <regex>
#include <set>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace mpm {
namespace {

using ::testing::HasSubstr;

TEST(SessionIdTest, NewIdsCarryTheNodeAndTwelveRandomHexDigits) {
  const std::regex shape("s-n1-[0-9a-f]{12}");
  std::set<std::string> seen;
  for (int i = 0; i < 1000; ++i) {
    const std::string id = NewSessionId("n1");
    EXPECT_TRUE(std::regex_match(id, shape)) << id;
    EXPECT_EQ(SessionIdNode(id), "n1");
    seen.insert(id);
  }
  EXPECT_EQ(seen.size(), 1000u);
  EXPECT_TRUE(std::regex_match(NewSessionId(""), std::regex("s-[0-9a-f]{12}")));
  EXPECT_EQ(SessionIdNode(NewSessionId("")), "");
  const std::string longest(kMaxNodeIdLength, 'z');
  EXPECT_EQ(SessionIdNode(NewSessionId(longest)), longest);
  EXPECT_EQ(SessionIdNode(NewSessionId("a-b-0")), "a-b-0");  // hyphens and digits in the node
}

TEST(SessionIdTest, NodeOfAnId) {
  EXPECT_EQ(SessionIdNode("s-n2-0123456789ab"), "n2");
  EXPECT_EQ(SessionIdNode("s-mpmd-0-0123456789ab"), "mpmd-0");
  EXPECT_EQ(SessionIdNode("s-0123456789ab-0123456789ab"), "0123456789ab");  // a node of hex digits
  // No node: old-style ids and everything else not of the shape (local: NOT_FOUND there).
  for (const char* id : {"s-0123456789ab", "s-1", "s-none", "", "s-", "s--0123456789ab",
                         "s-n2-0123456789a", "s-n2-0123456789abc", "s-n2-0123456789AB",
                         "s-N2-0123456789ab", "s-n_2-0123456789ab", "s-n2--0123456789ab",
                         "s--n2-0123456789ab", "x-n2-0123456789ab", "s-n2_0123456789ab"})
    EXPECT_EQ(SessionIdNode(id), "") << id;
  EXPECT_EQ(SessionIdNode("s-" + std::string(kMaxNodeIdLength + 1, 'a') + "-0123456789ab"), "");
}

TEST(SessionIdTest, NodeIdsAreChecked) {
  for (const char* good : {"n1", "a", "mpmd-0", "0", "a-b"}) EXPECT_TRUE(CheckNodeId(good).ok()) << good;
  EXPECT_TRUE(CheckNodeId(std::string(kMaxNodeIdLength, 'x')).ok());
  for (const std::string& bad : std::vector<std::string>{"", "-a", "a-", "N1", "n_1", "n.1", "n 1",
                                                          std::string(33, 'x')}) {
    const Status s = CheckNodeId(bad);
    EXPECT_EQ(s.code(), StatusCode::kInvalidArgument) << bad;
    EXPECT_THAT(s.message(), HasSubstr("--node-id: \"" + bad + "\" is not a node id")) << bad;
  }
  EXPECT_THAT(CheckNodeId("x y", "--peers").message(), HasSubstr("--peers: \"x y\""));
}

TEST(SessionIdTest, NodeIdFromHostName) {
  EXPECT_EQ(NodeIdFromHostName("mpmd-0"), "mpmd-0");
  EXPECT_EQ(NodeIdFromHostName("Build_Box.example.org"), "build-box");
  EXPECT_EQ(NodeIdFromHostName("-x-"), "x");
  EXPECT_EQ(NodeIdFromHostName(""), "node");
  EXPECT_EQ(NodeIdFromHostName("___"), "node");
  EXPECT_EQ(NodeIdFromHostName(".example.org"), "node");
  EXPECT_EQ(NodeIdFromHostName(std::string(31, 'a') + "-b"), std::string(31, 'a'));  // cut, then trimmed
  EXPECT_EQ(NodeIdFromHostName(std::string(40, 'h')), std::string(32, 'h'));
  EXPECT_TRUE(CheckNodeId(DefaultNodeId()).ok()) << DefaultNodeId();
}

TEST(SessionIdTest, ForeignMessageNamesTheNode) {
  EXPECT_EQ(ForeignSessionMessage("s-n2-0123456789ab", "n2"),
            "session s-n2-0123456789ab belongs to node n2, which is not reachable through this front");
}

}  // namespace
}  // namespace mpm
