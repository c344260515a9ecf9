// ListSessions' pages (simulation.proto), of one daemon's sessions or of every node's.
//
// One daemon: its sessions newest first (creation order); the page token is the creation
// sequence of the last session sent. A daemon with peers (peers.h): its own and its peers'
// sessions merged, newest first by create_time (then by id, descending, for equal times), the
// same order whichever node merges; the page token "t<seconds>.<nanos>.<id>" is the last sent
// session's key, so a client paging through a balancer may reach another node for the next
// page. Sessions created or deleted between pages neither repeat nor hide the others.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "base/status.h"
#include "mpm/v1/simulation.pb.h"
#include "session/session.h"

namespace mpm {

// A request's page size and filters, checked: INVALID_ARGUMENT naming page_size or states.
struct ListQuery {
  int page_size = 50;
  std::vector<SessionState> states;  // empty: all
  std::map<std::string, std::string> labels;
  std::string page_token;

  static Status Parse(const v1::ListSessionsRequest& request, ListQuery* query);
  bool Matches(const SessionInfo& info) const;
};

// A page of one daemon's sessions (`newest_first`: SessionManager::List's order).
Status LocalPage(const ListQuery& query, const std::vector<SessionInfo>& newest_first,
                 v1::ListSessionsResponse* response);

// A page of sessions gathered from several nodes, each already matching the query's filters
// (in any order; an id given twice counts once).
Status MergedPage(const ListQuery& query, std::vector<v1::Session> sessions,
                  v1::ListSessionsResponse* response);

}  // namespace mpm
