// A daemon's peers (mpmd --peers): the other daemons of one service behind a balancer. When a
// client lists its sessions, the daemon it reached asks every peer for that client's sessions
// (in parallel, with a short deadline) and merges them with its own (session_list.h), so a
// list through any front shows the caller's sessions on every node; a peer that does not
// answer is named in the answer instead.
//
// The fan-out calls carry x-mpm-local: 1 (a peer answers only its own sessions: no recursion)
// and the caller's authorization metadata as it came: each peer authenticates the caller
// itself, so a client sees only its own sessions on every node.
#pragma once

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include <grpcpp/server_context.h>

#include "base/status.h"
#include "channel/client_channel.h"
#include "mpm/v1/simulation.grpc.pb.h"

namespace mpm {

struct PeerAddress {
  std::string node;     // its --node-id
  std::string address;  // host:port
};

// Parses --peers "n1=host:port,n2=host:port" (spaces around entries allowed; empty: none).
// INVALID_ARGUMENT naming --peers for an entry without "=", a bad node id, an empty address or
// a node given twice.
Status ParsePeers(const std::string& spec, std::vector<PeerAddress>* peers);

struct PeerOptions {
  std::string peers;  // --peers
  ClientTls tls;      // --peer-tls-ca, --peer-tls-cert, --peer-tls-key: TLS to the peers
  std::chrono::milliseconds timeout{2000};  // --peer-timeout-ms: a peer's whole answer
};

// The caller's sessions on the peers, and the peers that did not answer.
struct PeerListing {
  std::vector<v1::Session> sessions;
  std::vector<std::string> unreachable_nodes;  // in --peers order
};

class Peers {
 public:
  // Parses options.peers and opens a channel per peer; the entry of node `self` is skipped, so
  // every daemon of a cluster can be given the same list. INVALID_ARGUMENT for bad peers or
  // TLS files (naming the flag).
  Status Open(const PeerOptions& options, const std::string& self);
  bool empty() const { return peers_.empty(); }
  const std::vector<PeerAddress>& addresses() const;

  // Every peer's sessions of the caller of `caller` matching `filter`'s states and labels (all
  // pages), asked in parallel; a peer that fails or does not answer within the timeout (or
  // the caller's deadline, if sooner) is named in unreachable_nodes and logged.
  PeerListing List(const grpc::ServerContext& caller, const v1::ListSessionsRequest& filter) const;

 private:
  struct Peer {
    PeerAddress address;
    std::unique_ptr<v1::Simulation::Stub> stub;
  };
  // One peer's sessions (all pages, before `deadline`), asked with the caller's
  // `authorization` metadata values.
  grpc::Status ListOne(const Peer& peer, const std::vector<std::string>& authorization,
                       const v1::ListSessionsRequest& filter,
                       std::chrono::system_clock::time_point deadline,
                       std::vector<v1::Session>* sessions) const;

  std::vector<Peer> peers_;
  std::vector<PeerAddress> addresses_;
  std::chrono::milliseconds timeout_{2000};
};

}  // namespace mpm
