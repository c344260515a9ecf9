#include "service/peers.h"

#include <algorithm>
#include <thread>

#include "base/log.h"
#include "channel/metadata.h"
#include "session/session_id.h"

namespace mpm {
namespace {

std::string Trim(const std::string& s) {
  const auto first = s.find_first_not_of(" \t");
  if (first == std::string::npos) return "";
  return s.substr(first, s.find_last_not_of(" \t") - first + 1);
}

// A stopped peer that comes back is asked again within this long (gRPC's default reconnect
// backoff grows to 120 s: a restarted node would stay "unreachable" for minutes).
constexpr std::chrono::milliseconds kMaxReconnectBackoff{1000};
// The caller's answer needs this much of its deadline after the fan-out.
constexpr std::chrono::milliseconds kAnswerMargin{100};

}  // namespace

Status ParsePeers(const std::string& spec, std::vector<PeerAddress>* peers) {
  peers->clear();
  std::size_t start = 0;
  while (start <= spec.size()) {
    const std::size_t comma = std::min(spec.find(',', start), spec.size());
    const std::string entry = Trim(spec.substr(start, comma - start));
    start = comma + 1;
    if (entry.empty()) continue;
    const std::size_t eq = entry.find('=');
    if (eq == std::string::npos)
      return InvalidArgumentError("--peers: \"" + entry + "\" is not node=host:port");
    PeerAddress peer{Trim(entry.substr(0, eq)), Trim(entry.substr(eq + 1))};
    if (Status s = CheckNodeId(peer.node, "--peers"); !s.ok()) return s;
    if (peer.address.empty()) return InvalidArgumentError("--peers: node " + peer.node + " has no address");
    for (const PeerAddress& earlier : *peers)
      if (earlier.node == peer.node) return InvalidArgumentError("--peers: node " + peer.node + " is given twice");
    peers->push_back(std::move(peer));
  }
  return Status::Ok();
}

Status Peers::Open(const PeerOptions& options, const std::string& self) {
  std::vector<PeerAddress> all;
  if (Status s = ParsePeers(options.peers, &all); !s.ok()) return s;
  std::shared_ptr<grpc::ChannelCredentials> creds;
  if (Status s = ClientCredentials(options.tls, "--peer-tls", &creds); !s.ok()) return s;
  timeout_ = options.timeout;
  peers_.clear();
  addresses_.clear();
  for (PeerAddress& a : all) {
    if (a.node == self) continue;
    auto stub = v1::Simulation::NewStub(OpenClientChannel(a.address, creds, kMaxReconnectBackoff));
    addresses_.push_back(a);
    peers_.push_back({std::move(a), std::move(stub)});
  }
  return Status::Ok();
}

const std::vector<PeerAddress>& Peers::addresses() const { return addresses_; }

grpc::Status Peers::ListOne(const Peer& peer, const std::vector<std::string>& authorization,
                            const v1::ListSessionsRequest& filter,
                            std::chrono::system_clock::time_point deadline,
                            std::vector<v1::Session>* sessions) const {
  v1::ListSessionsRequest request = filter;
  request.set_page_size(1000);
  request.clear_page_token();
  do {
    grpc::ClientContext context;
    context.set_deadline(deadline);
    context.AddMetadata(kLocalMetadata, "1");
    for (const std::string& value : authorization) context.AddMetadata(kAuthorizationMetadata, value);
    v1::ListSessionsResponse response;
    if (grpc::Status s = peer.stub->ListSessions(&context, request, &response); !s.ok()) return s;
    for (v1::Session& session : *response.mutable_sessions()) sessions->push_back(std::move(session));
    request.set_page_token(response.next_page_token());
  } while (!request.page_token().empty());
  return grpc::Status::OK;
}

PeerListing Peers::List(const grpc::ServerContext& caller, const v1::ListSessionsRequest& filter) const {
  const auto now = std::chrono::system_clock::now();
  auto deadline = now + timeout_;
  if (caller.deadline() - kAnswerMargin < deadline) deadline = caller.deadline() - kAnswerMargin;
  std::vector<std::string> authorization;
  const auto [begin, end] = caller.client_metadata().equal_range(kAuthorizationMetadata);
  for (auto it = begin; it != end; ++it) authorization.emplace_back(it->second.data(), it->second.size());

  std::vector<std::vector<v1::Session>> found(peers_.size());
  std::vector<grpc::Status> statuses(peers_.size());
  std::vector<std::thread> threads;
  for (std::size_t i = 0; i < peers_.size(); ++i)
    threads.emplace_back([&, i] { statuses[i] = ListOne(peers_[i], authorization, filter, deadline, &found[i]); });
  for (std::thread& t : threads) t.join();

  PeerListing out;
  for (std::size_t i = 0; i < peers_.size(); ++i) {
    if (!statuses[i].ok()) {
      const PeerAddress& a = peers_[i].address;
      out.unreachable_nodes.push_back(a.node);
      Log(LogLevel::kWarning, "ListSessions: peer " + a.node + " (" + a.address + ") did not answer: " +
                                  std::to_string(statuses[i].error_code()) + " " + statuses[i].error_message());
      continue;
    }
    for (v1::Session& s : found[i]) out.sessions.push_back(std::move(s));
  }
  return out;
}

}  // namespace mpm
