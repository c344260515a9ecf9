// ListSessions' pages (service/session_list.h): one daemon's in creation order with sequence
// tokens, and several nodes' merged newest first by create_time with tokens any node reads;
// filters, duplicates, bad tokens.
#include "service/session_list.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace mpm {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

v1::Session Made(const std::string& id, std::int64_t seconds, std::int32_t nanos = 0,
                 v1::SessionState state = v1::PAUSED) {
  v1::Session s;
  s.set_id(id);
  s.set_state(state);
  s.mutable_create_time()->set_seconds(seconds);
  s.mutable_create_time()->set_nanos(nanos);
  return s;
}

std::vector<std::string> Ids(const v1::ListSessionsResponse& r) {
  std::vector<std::string> out;
  for (const v1::Session& s : r.sessions()) out.push_back(s.id());
  return out;
}

ListQuery Query(int page_size, const std::string& token = "") {
  v1::ListSessionsRequest r;
  r.set_page_size(page_size);
  r.set_page_token(token);
  ListQuery q;
  EXPECT_TRUE(ListQuery::Parse(r, &q).ok());
  return q;
}

// Sessions of three nodes, created in the order a, b, c, d, e (e newest); c and d in the same
// nanosecond (then the larger id first).
std::vector<v1::Session> ThreeNodes() {
  return {Made("s-n2-00000000000b", 100, 5), Made("s-n1-00000000000a", 100, 1),
          Made("s-n3-00000000000e", 102), Made("s-n1-00000000000c", 101, 7),
          Made("s-n3-00000000000d", 101, 7)};
}

TEST(SessionListTest, MergedNewestFirstByCreateTimeThenId) {
  v1::ListSessionsResponse r;
  ASSERT_TRUE(MergedPage(Query(0), ThreeNodes(), &r).ok());
  EXPECT_THAT(Ids(r), ElementsAre("s-n3-00000000000e", "s-n3-00000000000d", "s-n1-00000000000c",
                                  "s-n2-00000000000b", "s-n1-00000000000a"));
  EXPECT_EQ(r.next_page_token(), "");
}

TEST(SessionListTest, MergedPagesFollowTheLastKeyWhateverChangedBetween) {
  v1::ListSessionsResponse first;
  ASSERT_TRUE(MergedPage(Query(2), ThreeNodes(), &first).ok());
  EXPECT_THAT(Ids(first), ElementsAre("s-n3-00000000000e", "s-n3-00000000000d"));
  EXPECT_EQ(first.next_page_token(), "t101.7.s-n3-00000000000d");
  // Meanwhile a new session appeared and d was deleted: neither repeats nor hides the rest.
  std::vector<v1::Session> now = ThreeNodes();
  now.erase(now.begin() + 4);
  now.push_back(Made("s-n2-00000000000f", 103));
  v1::ListSessionsResponse second;
  ASSERT_TRUE(MergedPage(Query(2, first.next_page_token()), now, &second).ok());
  EXPECT_THAT(Ids(second), ElementsAre("s-n1-00000000000c", "s-n2-00000000000b"));
  v1::ListSessionsResponse third;
  ASSERT_TRUE(MergedPage(Query(2, second.next_page_token()), now, &third).ok());
  EXPECT_THAT(Ids(third), ElementsAre("s-n1-00000000000a"));
  EXPECT_EQ(third.next_page_token(), "");
}

TEST(SessionListTest, MergedCountsASessionListedTwiceOnce) {
  std::vector<v1::Session> twice = ThreeNodes();
  twice.push_back(twice[0]);  // a peer address that leads to a node already asked
  v1::ListSessionsResponse r;
  ASSERT_TRUE(MergedPage(Query(0), twice, &r).ok());
  EXPECT_EQ(r.sessions_size(), 5);
  v1::ListSessionsResponse page;
  ASSERT_TRUE(MergedPage(Query(4), twice, &page).ok());  // the duplicate takes no place on it
  EXPECT_THAT(Ids(page), ElementsAre("s-n3-00000000000e", "s-n3-00000000000d", "s-n1-00000000000c",
                                     "s-n2-00000000000b"));
}

TEST(SessionListTest, BadTokensAreInvalidArguments) {
  for (const char* token : {"t", "t1", "t1.2", "tx.2.s-1", "t1.x.s-1", "t1.1234567890.s-1", "12", "-1", " 3"}) {
    v1::ListSessionsResponse r;
    const Status s = MergedPage(Query(0, token), ThreeNodes(), &r);
    EXPECT_EQ(s.code(), StatusCode::kInvalidArgument) << token;
    EXPECT_THAT(s.message(), HasSubstr("page_token: not a token from a previous ListSessions")) << token;
  }
  // Sequence tokens (one daemon's) are digits only.
  for (const char* token : {"t1.2.s-1", "-1", " 3", "12345678901234567890"}) {
    v1::ListSessionsResponse r;
    EXPECT_EQ(LocalPage(Query(0, token), {}, &r).code(), StatusCode::kInvalidArgument) << token;
  }
}

TEST(SessionListTest, LocalPagesInCreationOrderWithFilters) {
  std::vector<SessionInfo> newest_first;
  for (int i = 5; i >= 1; --i) {
    SessionInfo info;
    info.id = "s-n1-00000000000" + std::to_string(i);
    info.sequence = i;
    info.state = i % 2 ? SessionState::kPaused : SessionState::kCompleted;
    info.labels = {{"team", i <= 3 ? "a" : "b"}};
    newest_first.push_back(info);
  }
  v1::ListSessionsResponse first;
  ASSERT_TRUE(LocalPage(Query(2), newest_first, &first).ok());
  EXPECT_THAT(Ids(first), ElementsAre("s-n1-000000000005", "s-n1-000000000004"));
  EXPECT_EQ(first.next_page_token(), "4");
  v1::ListSessionsResponse rest;
  ASSERT_TRUE(LocalPage(Query(10, "4"), newest_first, &rest).ok());
  EXPECT_THAT(Ids(rest), ElementsAre("s-n1-000000000003", "s-n1-000000000002", "s-n1-000000000001"));

  v1::ListSessionsRequest r;
  r.add_states(v1::PAUSED);
  (*r.mutable_labels())["team"] = "a";
  ListQuery q;
  ASSERT_TRUE(ListQuery::Parse(r, &q).ok());
  v1::ListSessionsResponse filtered;
  ASSERT_TRUE(LocalPage(q, newest_first, &filtered).ok());
  EXPECT_THAT(Ids(filtered), ElementsAre("s-n1-000000000003", "s-n1-000000000001"));

  r.set_page_size(1001);
  EXPECT_THAT(ListQuery::Parse(r, &q).message(), HasSubstr("page_size: must be in [0, 1000]"));
}

}  // namespace
}  // namespace mpm
