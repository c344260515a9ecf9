// What commands print: JSON (--json, one object per line) or human-readable lines, and the
// live progress bar (only on a terminal, or with --progress).
#pragma once

#include <cstdio>
#include <string>

#include <google/protobuf/message.h>

#include "mpm/v1/simulation.pb.h"

namespace mpm::cli {

// The message as one line of JSON (proto3 JSON mapping, field names as in the .proto).
std::string ToJson(const google::protobuf::Message& message);
const char* StateName(v1::SessionState state);
// "s-1a2b3c  RUNNING    120/301 frames  scene \"seed\""
std::string SessionLine(const v1::Session& session);
// Several "key: value" lines.
std::string SessionDetails(const v1::Session& session);

class ProgressDisplay {
 public:
  // `bar`: redraw one line in place (a terminal); else one plain line per update.
  explicit ProgressDisplay(bool bar, std::FILE* out = stdout) : bar_(bar), out_(out) {}
  void Update(const v1::Session& session);
  void Finish(const v1::Session& session);  // final line with the end state

 private:
  bool bar_;
  std::FILE* out_;
  bool drawn_ = false;
  std::string last_;  // the line shown last
};

// Whether stdout is a terminal.
bool StdoutIsTerminal();

}  // namespace mpm::cli
