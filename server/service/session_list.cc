#include "service/session_list.h"

#include <algorithm>
#include <cstdint>
#include <tuple>

#include "service/proto_convert.h"

namespace mpm {
namespace {

bool Digits(const std::string& s, std::size_t max) {
  return !s.empty() && s.size() <= max && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

Status BadToken() { return InvalidArgumentError("page_token: not a token from a previous ListSessions"); }

// A merged list's order: newest first; for equal create times, the larger id first.
struct MergeKey {
  std::int64_t seconds = 0;
  std::int32_t nanos = 0;
  std::string id;

  static MergeKey Of(const v1::Session& s) { return {s.create_time().seconds(), s.create_time().nanos(), s.id()}; }
  // True when `a` comes before `b` in the list.
  friend bool operator<(const MergeKey& a, const MergeKey& b) {
    return std::tie(b.seconds, b.nanos, b.id) < std::tie(a.seconds, a.nanos, a.id);
  }
  std::string Token() const { return "t" + std::to_string(seconds) + "." + std::to_string(nanos) + "." + id; }
  // "t<seconds>.<nanos>.<id>"; seconds may be negative (a clock before 1970).
  static Status Parse(const std::string& token, MergeKey* key) {
    const std::size_t dot1 = token.find('.'), dot2 = token.find('.', dot1 == std::string::npos ? 0 : dot1 + 1);
    if (token.empty() || token[0] != 't' || dot1 == std::string::npos || dot2 == std::string::npos)
      return BadToken();
    std::string seconds = token.substr(1, dot1 - 1);
    const bool negative = !seconds.empty() && seconds[0] == '-';
    if (negative) seconds.erase(0, 1);
    const std::string nanos = token.substr(dot1 + 1, dot2 - dot1 - 1);
    if (!Digits(seconds, 18) || !Digits(nanos, 9)) return BadToken();
    key->seconds = (negative ? -1 : 1) * std::stoll(seconds);
    key->nanos = std::stoi(nanos);
    key->id = token.substr(dot2 + 1);
    return Status::Ok();
  }
};

}  // namespace

Status ListQuery::Parse(const v1::ListSessionsRequest& request, ListQuery* query) {
  if (request.page_size() < 0 || request.page_size() > 1000)
    return InvalidArgumentError("page_size: must be in [0, 1000] (0 = 50)");
  query->page_size = request.page_size() == 0 ? 50 : request.page_size();
  if (Status s = FromProto(request.states(), &query->states); !s.ok()) return s;
  query->labels = {request.labels().begin(), request.labels().end()};
  query->page_token = request.page_token();
  return Status::Ok();
}

bool ListQuery::Matches(const SessionInfo& info) const {
  if (!states.empty() && std::find(states.begin(), states.end(), info.state) == states.end()) return false;
  for (const auto& [k, v] : labels) {
    auto it = info.labels.find(k);
    if (it == info.labels.end() || it->second != v) return false;
  }
  return true;
}

Status LocalPage(const ListQuery& query, const std::vector<SessionInfo>& newest_first,
                 v1::ListSessionsResponse* response) {
  std::uint64_t before = UINT64_MAX;  // page token: the sequence of the last session sent
  if (!query.page_token.empty()) {
    // Digits only: std::stoull alone also takes " 3" and "-1" (as 2^64 - 1).
    if (!Digits(query.page_token, 19)) return BadToken();
    before = std::stoull(query.page_token);
  }
  int sent = 0;
  for (const SessionInfo& info : newest_first) {
    if (info.sequence >= before || !query.Matches(info)) continue;
    if (sent == query.page_size) {
      response->set_next_page_token(std::to_string(before));
      break;
    }
    ToProto(info, response->add_sessions());
    before = info.sequence;
    ++sent;
  }
  return Status::Ok();
}

Status MergedPage(const ListQuery& query, std::vector<v1::Session> sessions,
                  v1::ListSessionsResponse* response) {
  MergeKey after;
  const bool paged = !query.page_token.empty();
  if (paged)
    if (Status s = MergeKey::Parse(query.page_token, &after); !s.ok()) return s;
  std::sort(sessions.begin(), sessions.end(),
            [](const v1::Session& a, const v1::Session& b) { return MergeKey::Of(a) < MergeKey::Of(b); });
  int sent = 0;
  const v1::Session* last = nullptr;
  for (v1::Session& s : sessions) {
    if (last && s.id() == last->id()) continue;  // a node listed twice
    if (paged && !(after < MergeKey::Of(s))) continue;
    if (sent == query.page_size) {
      response->set_next_page_token(MergeKey::Of(*last).Token());
      break;
    }
    *response->add_sessions() = std::move(s);
    last = &response->sessions(sent);
    ++sent;
  }
  return Status::Ok();
}

}  // namespace mpm
