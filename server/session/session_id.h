// Session ids and the node that owns them.
//
// A daemon has a node id (mpmd --node-id): 1 to 32 characters of a-z, 0-9 and '-', neither
// first nor last a '-'. Its session ids are "s-<node>-<12 hex digits>", so any front can tell
// a session's owner from the id alone; clients treat ids as opaque. Ids of daemons before
// nodes existed, "s-<12 hex digits>" (and anything else not of that shape), carry no node:
// they belong to whichever daemon holds them.
#pragma once

#include <string>

#include "base/status.h"

namespace mpm {

constexpr std::size_t kMaxNodeIdLength = 32;

// OK for a valid node id; INVALID_ARGUMENT naming `flag` and the rule otherwise.
Status CheckNodeId(const std::string& node, const std::string& flag = "--node-id");

// A valid node id made from a host name: its first label (before the first '.'), lower case,
// every other character outside [a-z0-9-] made '-', cut to 32 characters, '-' trimmed from
// both ends; "node" when nothing is left.
std::string NodeIdFromHostName(const std::string& host);
// NodeIdFromHostName of this machine's host name (gethostname).
std::string DefaultNodeId();

// A fresh random id "s-<node>-<12 hex>", or "s-<12 hex>" for an empty node.
std::string NewSessionId(const std::string& node);

// The node an id names: "n2" for "s-n2-0123456789ab"; empty for an id without a node
// (old-style "s-0123456789ab", or any other text).
std::string SessionIdNode(const std::string& id);

// The message of a call for a session of another node: "session s-n2-... belongs to node
// n2, which is not reachable through this front".
std::string ForeignSessionMessage(const std::string& id, const std::string& node);

}  // namespace mpm
