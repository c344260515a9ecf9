#include "scene/scene_json.h"

#include <fstream>
#include <sstream>

#include <google/protobuf/util/json_util.h>

namespace mpm {

Status ParseSceneJson(const std::string& json, const std::string& source, v1::Scene* scene) {
  google::protobuf::util::JsonParseOptions options;
  options.ignore_unknown_fields = false;
  scene->Clear();
  const auto status = google::protobuf::util::JsonStringToMessage(json, scene, options);
  if (!status.ok()) {
    // protobuf's message may end in a caret diagram on extra lines: keep the first line.
    std::string message(status.message());
    message = message.substr(0, message.find('\n'));
    return InvalidArgumentError(source + ": not a valid mpm.v1.Scene: " + message);
  }
  return Status::Ok();
}

Status LoadSceneFile(const std::string& path, v1::Scene* scene) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return {StatusCode::kNotFound, path + ": cannot read scene file"};
  std::ostringstream text;
  text << in.rdbuf();
  return ParseSceneJson(text.str(), path, scene);
}

std::string SceneToJson(const v1::Scene& scene) {
  google::protobuf::util::JsonPrintOptions options;
  options.add_whitespace = true;
  options.preserve_proto_field_names = true;
  std::string out;
  (void)google::protobuf::util::MessageToJsonString(scene, &out, options);
  return out;
}

}  // namespace mpm
