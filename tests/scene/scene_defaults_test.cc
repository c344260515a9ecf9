// The one table of scene defaults (core/scene_defaults.h): every default that the comments of
// proto/mpm/v1/scene.proto document agrees with it, the structs start from it, and a scene that
// sets nothing builds it.
#include "core/scene_defaults.h"

#include <cmath>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>

#include <gtest/gtest.h>

#include "core/model.h"
#include "scene/scene_builder.h"
#include "scene/scene_json.h"
#include "scene/scene_limits.h"
#include "scene/scene_setup.h"
#include "surface/mesher.h"

namespace mpm {
namespace {

namespace d = defaults;

std::string ReadProto() {
  std::ifstream in(MPM_SCENE_PROTO);
  std::ostringstream text;
  text << in.rdbuf();
  EXPECT_FALSE(text.str().empty()) << MPM_SCENE_PROTO;
  return text.str();
}

// The comment above each field of the proto, keyed "Message.field" (a oneof counts as a field).
std::map<std::string, std::string> FieldComments(const std::string& proto) {
  static const std::regex kBlock(R"((message|enum|oneof) (\w+) \{)");
  static const std::regex kField(R"((optional |repeated )?[\w.]+ (\w+) = \d+;.*)");
  std::map<std::string, std::string> out;
  std::vector<std::pair<std::string, std::string>> blocks;  // kind, name
  std::string comment;
  std::istringstream in(proto);
  for (std::string line; std::getline(in, line);) {
    line.erase(0, line.find_first_not_of(' '));
    std::smatch m;
    std::string message;
    for (const auto& [kind, name] : blocks)
      if (kind == "message") message = name;
    if (line.rfind("//", 0) == 0) {
      comment += line.substr(line.size() > 2 && line[2] == ' ' ? 3 : 2) + " ";
      continue;
    }
    if (std::regex_match(line, m, kBlock)) {
      if (m[1] == "oneof") out[message + "." + m[2].str()] = comment;
      blocks.emplace_back(m[1].str(), m[2].str());
    } else if (line == "}") {
      if (!blocks.empty()) blocks.pop_back();
    } else if (!blocks.empty() && blocks.back().first != "enum" &&
               std::regex_match(line, m, kField)) {
      out[message + "." + m[2].str()] = comment;
    }
    comment.clear();
  }
  return out;
}

// The text after "Default" (and a colon) up to the end of its sentence: "128", "(0, -9.8, 0)".
std::string DocumentedDefault(const std::string& comment) {
  const std::size_t at = comment.find("Default");
  if (at == std::string::npos) return "";
  std::size_t begin = at + 7;
  while (begin < comment.size() && (comment[begin] == ':' || comment[begin] == ' ')) ++begin;
  std::size_t end = begin;
  while (end < comment.size() && comment[end] != ';' &&
         !(comment[end] == '.' && (end + 1 == comment.size() || comment[end + 1] == ' ')))
    ++end;
  return comment.substr(begin, end - begin);
}

// What a documented default must read: `form` with a number for each "{}" (decimal, 1e-4 or
// a fraction like 1/120) equal to `values` in float; a remark in parentheses may follow.
struct Expected {
  std::string form;
  std::vector<double> values;
};

::testing::AssertionResult Agrees(const std::string& text, const Expected& e) {
  static const std::regex kNumber(R"(^-?[0-9]+(\.[0-9]+)?(e-?[0-9]+)?(/[0-9]+)?)");
  std::size_t pos = 0, value = 0, literal_begin = 0;
  while (true) {
    const std::size_t hole = e.form.find("{}", literal_begin);
    const std::string literal =
        e.form.substr(literal_begin, hole == std::string::npos ? hole : hole - literal_begin);
    if (text.compare(pos, literal.size(), literal) != 0)
      return ::testing::AssertionFailure()
             << "\"" << text << "\" is not of the form \"" << e.form << "\"";
    pos += literal.size();
    if (hole == std::string::npos) break;
    std::smatch m;
    const std::string rest = text.substr(pos);
    if (!std::regex_search(rest, m, kNumber))
      return ::testing::AssertionFailure() << "no number at \"" << rest << "\"";
    const std::string number = m.str();
    const std::size_t slash = number.find('/');
    const double x = slash == std::string::npos
                         ? std::stod(number)
                         : std::stod(number.substr(0, slash)) / std::stod(number.substr(slash + 1));
    if (float(x) != float(e.values.at(value)))
      return ::testing::AssertionFailure() << "\"" << text << "\" documents " << number
                                           << ", the table has " << e.values[value];
    pos += number.size();
    ++value;
    literal_begin = hole + 2;
  }
  if (pos != text.size() && text.compare(pos, 2, " (") != 0)
    return ::testing::AssertionFailure() << "\"" << text << "\" goes on after \"" << e.form << "\"";
  return ::testing::AssertionSuccess();
}

TEST(SceneDefaultsTest, ProtoCommentsAgreeWithTheTable) {
  const Material material;  // the materials' table (core/material.h)
  const Wall wall;
  const double per_cell = 1 / d::kSpacingCells;
  // proto3's zero values ("", 0, none, false) are taken as they come.
  const std::map<std::string, Expected> expected{
      {"Scene.name", {"\"\"", {}}},
      {"Scene.gravity", {"({}, {}, {})", {0, d::kGravityY, 0}}},
      {"Scene.seed", {"{}", {0}}},
      {"Domain.extent", {"({}, {}, {})", {d::kExtent, d::kExtent, d::kExtent}}},
      {"Domain.resolution", {"{}", {d::kResolution}}},
      {"Domain.boundary_cells", {"{}", {d::kBoundaryCells}}},
      {"Domain.walls", {"SEPARATE, no friction", {}}},  // Wall{}, checked below
      {"Wall.friction", {"{}", {wall.friction}}},
      {"Time.frame_duration", {"{}", {d::kFrameDuration}}},
      {"Time.frames", {"{}", {d::kFrames}}},
      {"Time.step", {"fixed dt = {} s", {d::kFixedDt}}},
      {"FixedStep.dt", {"{}", {d::kFixedDt}}},
      {"CflStep.cfl", {"{}", {d::kCfl}}},
      {"CflStep.wave_cfl", {"{}", {d::kWaveCfl}}},
      {"CflStep.dt_max", {"{}", {d::kDtMax}}},
      {"Material.density", {"{}", {d::kDensity}}},
      {"Fluid.bulk_modulus", {"{}", {material.bulk_modulus}}},
      {"Elastic.youngs_modulus", {"{}", {material.youngs_modulus}}},
      {"Elastic.poisson_ratio", {"{}", {material.poisson_ratio}}},
      {"Snow.youngs_modulus", {"{}", {material.youngs_modulus}}},
      {"Snow.poisson_ratio", {"{}", {material.poisson_ratio}}},
      {"Snow.hardening", {"{}", {material.hardening}}},
      {"Snow.theta_c", {"{}", {material.theta_c}}},
      {"Snow.theta_s", {"{}", {material.theta_s}}},
      {"Fluid.viscosity", {"{}", {material.viscosity}}},
      {"Sand.youngs_modulus", {"{}", {material.youngs_modulus}}},
      {"Sand.poisson_ratio", {"{}", {material.poisson_ratio}}},
      {"Sand.friction_angle_deg", {"{}", {material.friction_angle_deg}}},
      {"Sand.cohesion", {"{}", {material.cohesion}}},
      {"Plasticine.youngs_modulus", {"{}", {material.youngs_modulus}}},
      {"Plasticine.poisson_ratio", {"{}", {material.poisson_ratio}}},
      {"Plasticine.yield_stress", {"{}", {material.yield_stress}}},
      {"Plasticine.hardening", {"{}", {material.plastic_hardening}}},
      {"NeoHookean.youngs_modulus", {"{}", {material.youngs_modulus}}},
      {"NeoHookean.poisson_ratio", {"{}", {material.poisson_ratio}}},
      {"Object.velocity", {"{}", {0}}},
      {"Object.density", {"the material's", {}}},
      {"Object.material_overrides", {"none", {}}},
      {"Transform.translation", {"{}", {0}}},
      {"Transform.scale", {"{}", {d::kScale}}},
      {"Transform.rotation_deg", {"{}", {0}}},
      {"Transform.fit", {"none: the mesh's coordinates are metres", {}}},
      {"Fit.keep_aspect", {d::kFitKeepAspect ? "true" : "false", {}}},
      {"Sampling.spacing", {"dx / {} ({} particles per cell)", {per_cell, std::pow(per_cell, 3)}}},
      {"Sampling.jitter", {"{}", {d::kJitter}}},
      {"Output.attributes", {"none", {}}},
      {"Output.meshing", {"false", {}}},
      {"Output.mesh_resolution", {"{}", {d::kMeshResolution}}},
      {"Output.iso_level", {"{}", {d::kIsoLevel}}},
      {"Output.mesh_smoothing", {"{}", {d::kMeshSmoothing}}},
      {"Surface.radius", {"{}", {d::kSurfaceRadius}}},
      {"Surface.iso", {"{}", {d::kSurfaceIso}}},
      {"Surface.resolution", {"{}", {d::kMeshResolution}}},
      {"Scene.colliders", {"none", {}}},
      {"Collider.behavior", {"SEPARATE", {}}},  // Wall{}, checked below
      {"Collider.friction", {"{}", {wall.friction}}},
      {"Collider.motion", {"static", {}}},
      {"Collider.output_mesh", {d::kColliderOutputMesh ? "true" : "false", {}}},
      {"PlaneShape.point", {"the origin", {}}},
      {"ColliderMotion.velocity", {"{}", {0}}},
      {"ColliderKey.translation", {"{}", {0}}},
      {"ColliderKey.rotation_deg", {"{}", {0}}},
  };
  std::set<std::string> documented;
  for (const auto& [field, comment] : FieldComments(ReadProto())) {
    const std::string text = DocumentedDefault(comment);
    if (text.empty()) continue;
    documented.insert(field);
    const auto it = expected.find(field);
    if (it == expected.end()) {
      ADD_FAILURE() << field << " documents the default \"" << text
                    << "\": add it to core/scene_defaults.h and to this test";
      continue;
    }
    EXPECT_TRUE(Agrees(text, it->second)) << field;
  }
  for (const auto& [field, e] : expected)
    EXPECT_TRUE(documented.count(field)) << field << " documents no default";
  EXPECT_EQ(wall.behavior, WallBehavior::kSeparate);
  EXPECT_EQ(wall.friction, 0);
}

TEST(SceneDefaultsTest, ProtoCommentsAgreeOnLimitsAndSmoothing) {
  const std::map<std::string, std::string> comments = FieldComments(ReadProto());
  const SceneLimits limits;
  std::smatch m;
  static const std::regex kLimit(R"(the server's limit \(default ([0-9]+)\))");
  ASSERT_TRUE(std::regex_search(comments.at("Domain.resolution"), m, kLimit));
  EXPECT_EQ(std::stod(m[1].str()), limits.max_resolution);
  ASSERT_TRUE(std::regex_search(comments.at("Time.frames"), m, kLimit));
  EXPECT_EQ(std::stod(m[1].str()), limits.max_frames);
  static const std::regex kTaubin(R"(\(lambda ([-0-9.]+), mu ([-0-9.]+)\))");
  ASSERT_TRUE(std::regex_search(comments.at("Output.mesh_smoothing"), m, kTaubin));
  EXPECT_EQ(std::stod(m[1].str()), d::kTaubinLambda);
  EXPECT_EQ(std::stod(m[2].str()), d::kTaubinMu);
}

TEST(SceneDefaultsTest, StructsStartFromTheTable) {
  const Model model;
  EXPECT_EQ(model.resolution, Vec3i::Constant(d::kResolution));
  EXPECT_EQ(model.dx, Real(d::kExtent) / d::kResolution);
  EXPECT_EQ(model.bound, d::kBoundaryCells);
  EXPECT_EQ(model.gravity, Vec3(0, Real(d::kGravityY), 0));
  EXPECT_EQ(model.frame_dt, d::kFrameDuration);
  EXPECT_EQ(model.time_step.mode, TimeStepMode::kFixed);
  EXPECT_EQ(model.time_step.dt, d::kFixedDt);
  EXPECT_EQ(model.time_step.cfl, d::kCfl);
  EXPECT_EQ(model.time_step.wave_cfl, d::kWaveCfl);
  EXPECT_EQ(model.time_step.dt_max, d::kDtMax);
  const SceneSetup setup;
  EXPECT_EQ(setup.frames, d::kFrames);
  EXPECT_EQ(setup.output.mesh_resolution, d::kMeshResolution);
  EXPECT_EQ(setup.output.iso_level, d::kIsoLevel);
  EXPECT_EQ(setup.output.mesh_smoothing, d::kMeshSmoothing);
  const MesherOptions mesher;
  EXPECT_EQ(mesher.resolution, d::kMeshResolution);
  EXPECT_EQ(mesher.iso_level, d::kIsoLevel);
  EXPECT_EQ(mesher.smoothing_iterations, d::kMeshSmoothing);
  EXPECT_EQ(mesher.taubin_lambda, d::kTaubinLambda);
  EXPECT_EQ(mesher.taubin_mu, d::kTaubinMu);
}

TEST(SceneDefaultsTest, ASceneThatSetsNothingBuildsTheTable) {
  v1::Scene scene;
  ASSERT_TRUE(ParseSceneJson(R"({"objects": [{"name": "b", "material": "fluid",
      "box": {"size": {"x": 0.25, "y": 0.25, "z": 0.25}},
      "transform": {"translation": {"x": 0.5, "y": 0.5, "z": 0.5}}}]})", "test", &scene).ok());
  SceneSetup setup;
  std::vector<std::string> warnings;
  ASSERT_TRUE(BuildScene(scene, SceneBuildOptions{}, &setup, &warnings).ok());
  const Model& m = setup.model;
  const Model model;
  EXPECT_EQ(m.resolution, model.resolution);
  EXPECT_EQ(m.dx, model.dx);
  EXPECT_EQ(m.bound, model.bound);
  EXPECT_EQ(m.gravity, model.gravity);
  EXPECT_EQ(m.frame_dt, model.frame_dt);
  EXPECT_EQ(m.time_step.mode, TimeStepMode::kFixed);
  EXPECT_EQ(m.time_step.dt, model.time_step.dt);
  EXPECT_EQ(setup.frames, d::kFrames);
  EXPECT_FALSE(setup.output.meshing);
  EXPECT_EQ(setup.output.mesh_resolution, d::kMeshResolution);
  EXPECT_EQ(setup.output.iso_level, d::kIsoLevel);
  EXPECT_EQ(setup.output.mesh_smoothing, d::kMeshSmoothing);
  // Spacing dx / 2 on an unjittered lattice: 0.25 m at 1/256 m is 64 particles a side, each of
  // volume spacing^3 and mass density * volume.
  const Particles& p = setup.state.particles;
  const double spacing = d::kExtent / d::kResolution * d::kSpacingCells;
  EXPECT_EQ(p.size(), std::size_t(64 * 64 * 64));
  EXPECT_EQ(p.vol0[0], Real(spacing * spacing * spacing));
  EXPECT_EQ(p.mass[0], Real(d::kDensity * spacing * spacing * spacing));
}

}  // namespace
}  // namespace mpm
