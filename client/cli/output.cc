#include "cli/output.h"

#include <unistd.h>

#include <cmath>

#include <google/protobuf/util/json_util.h>

namespace mpm::cli {

std::string ToJson(const google::protobuf::Message& message) {
  std::string out;
  google::protobuf::util::JsonPrintOptions options;
  options.preserve_proto_field_names = true;
  options.always_print_primitive_fields = true;
  (void)google::protobuf::util::MessageToJsonString(message, &out, options);
  return out;
}

const char* StateName(v1::SessionState state) {
  return state == v1::SESSION_STATE_UNSPECIFIED ? "UNKNOWN" : v1::SessionState_Name(state).c_str();
}

std::string SessionLine(const v1::Session& s) {
  char line[512];
  std::snprintf(line, sizeof(line), "%-16s %-10s %5lld/%-5lld frames  scene \"%s\"%s%s", s.id().c_str(),
                StateName(s.state()), static_cast<long long>(s.progress().frames_done()),
                static_cast<long long>(s.progress().frames_total()), s.scene_name().c_str(),
                s.error().empty() ? "" : "  error: ", s.error().c_str());
  return line;
}

namespace {

std::string Duration(double seconds) {
  if (!(seconds >= 0) || seconds > 1e7) return "--:--";
  const long long t = std::llround(seconds);
  char out[32];
  if (t >= 3600) std::snprintf(out, sizeof(out), "%lld:%02lld:%02lld", t / 3600, t / 60 % 60, t % 60);
  else std::snprintf(out, sizeof(out), "%lld:%02lld", t / 60, t % 60);
  return out;
}

}  // namespace

std::string SessionDetails(const v1::Session& s) {
  std::string out;
  const auto add = [&](const char* key, const std::string& value) {
    out += std::string(key) + ": " + value + "\n";
  };
  add("id", s.id());
  add("state", StateName(s.state()));
  add("scene", s.scene_name());
  add("owner", s.owner());
  add("frames", std::to_string(s.progress().frames_done()) + " / " + std::to_string(s.progress().frames_total()));
  add("sim time", std::to_string(s.progress().sim_time()) + " s");
  add("substeps", std::to_string(s.progress().substeps()));
  if (s.state() == v1::RUNNING) {
    add("substeps/s", std::to_string(std::lround(s.progress().substeps_per_second())));
    add("eta", Duration(s.progress().eta_seconds()));
  }
  add("particles", std::to_string(s.particle_count()));
  for (const v1::ObjectInfo& o : s.objects())
    add("object", o.name() + " (" + o.material() + ", " + o.material_model() + ", " +
                      std::to_string(o.particles()) + " particles)");
  for (const v1::ColliderInfo& c : s.colliders())
    add("collider", c.name() + " (" + c.shape() + (c.output_mesh() ? ")" : ", not shown)"));
  add("frames held", s.oldest_frame() < 0 ? "none"
                                          : std::to_string(s.oldest_frame()) + ".." + std::to_string(s.newest_frame()));
  add("meshing", s.meshing() ? "yes" : "no");
  for (const auto& [k, v] : s.labels()) add("label", k + "=" + v);
  for (const std::string& w : s.warnings()) add("warning", w);
  if (!s.error().empty()) add("error", s.error());
  return out;
}

void ProgressDisplay::Update(const v1::Session& s) {
  const v1::Progress& p = s.progress();
  const double fraction = p.frames_total() > 0 ? double(p.frames_done()) / p.frames_total() : 0;
  char text[256];
  std::snprintf(text, sizeof(text), "%lld/%lld frames  t=%.3f s  %6.0f substeps/s  ETA %s  %s",
                static_cast<long long>(p.frames_done()), static_cast<long long>(p.frames_total()),
                p.sim_time(), p.substeps_per_second(), Duration(p.eta_seconds()).c_str(), StateName(s.state()));
  // The last frame's PROGRESS and the COMPLETED that follows show the same line: once.
  if (last_ == text) return;
  last_ = text;
  if (bar_) {
    constexpr int kWidth = 30;
    const int filled = static_cast<int>(fraction * kWidth);
    std::string bar(filled, '#');
    bar.resize(kWidth, '.');
    std::fprintf(out_, "\r\033[K[%s] %s", bar.c_str(), text);
    drawn_ = true;
  } else {
    std::fprintf(out_, "%s %s\n", s.id().c_str(), text);
  }
  std::fflush(out_);
}

void ProgressDisplay::Finish(const v1::Session& s) {
  if (bar_ && drawn_) std::fprintf(out_, "\n");
  std::fprintf(out_, "%s\n", SessionLine(s).c_str());
  std::fflush(out_);
}

bool StdoutIsTerminal() { return isatty(STDOUT_FILENO) == 1; }

}  // namespace mpm::cli
