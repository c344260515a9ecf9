// The checks scene validation is made of (scene_validation.h, collider_validation.h): each
// records "field: value reason" in a Problems list when it fails.
#pragma once

#include <string>

#include "base/problems.h"
#include "mpm/v1/scene.pb.h"

namespace mpm {

std::string Num(double x);                 // FormatNumber
std::string Quoted(const std::string& s);  // "s", capped as CapEcho does
// v in [lo, hi] (lo_open: (lo, ...; hi_open: ..., hi)), and finite.
void InRange(Problems* p, const std::string& field, double v, double lo, double hi, bool lo_open,
             bool hi_open);
void Positive(Problems* p, const std::string& field, double v);     // finite and > 0
void NonNegative(Problems* p, const std::string& field, double v);  // finite and >= 0
void CheckVec3Finite(Problems* p, const std::string& field, const v1::Vec3& v);
void CheckWall(Problems* p, const std::string& field, const v1::Wall& w);  // friction in [0, 10]
// Exactly one of path and data; format with data. `field` names the MeshShape.
void CheckMeshShape(Problems* p, const std::string& field, const v1::MeshShape& m);
// A Transform at `field`: finite translation and rotation, positive scales, fit only for a mesh
// and not with a scale.
void CheckTransform(Problems* p, const std::string& field, const v1::Transform& tr, bool is_mesh);

}  // namespace mpm
