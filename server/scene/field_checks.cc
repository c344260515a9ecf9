#include "scene/field_checks.h"

#include <cmath>

namespace mpm {

std::string Num(double x) { return FormatNumber(x); }

std::string Quoted(const std::string& name) {
  std::string q(1, '"');
  q += CapEcho(name);
  q += '"';
  return q;
}

void InRange(Problems* p, const std::string& field, double v, double lo, double hi, bool lo_open,
             bool hi_open) {
  const bool ok = std::isfinite(v) && (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  p->Check(ok, field, Num(v) + " is outside " + (lo_open ? "(" : "[") + Num(lo) + ", " + Num(hi) +
                          (hi_open ? ")" : "]"));
}

void Positive(Problems* p, const std::string& field, double v) {
  p->Check(std::isfinite(v) && v > 0, field, Num(v) + " must be > 0");
}

void NonNegative(Problems* p, const std::string& field, double v) {
  p->Check(std::isfinite(v) && v >= 0, field, Num(v) + " must be >= 0");
}

void CheckVec3Finite(Problems* p, const std::string& field, const v1::Vec3& v) {
  p->Check(std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z()), field,
           "must be finite");
}

void CheckWall(Problems* p, const std::string& field, const v1::Wall& w) {
  InRange(p, field + ".friction", w.friction(), 0, 10, false, false);
}

void CheckMeshShape(Problems* p, const std::string& field, const v1::MeshShape& m) {
  p->Check(m.path().empty() != m.data().empty(), field, "needs exactly one of path, data");
  p->Check(m.data().empty() || !m.format().empty(), field + ".format",
           "is required with data (a file extension such as \"obj\")");
}

void CheckTransform(Problems* p, const std::string& field, const v1::Transform& tr, bool is_mesh) {
  CheckVec3Finite(p, field + ".translation", tr.translation());
  CheckVec3Finite(p, field + ".rotation_deg", tr.rotation_deg());
  if (tr.has_scale()) Positive(p, field + ".scale", tr.scale());
  if (tr.has_scale_xyz()) {
    p->Check(!tr.has_scale(), field, "give scale or scale_xyz, not both");
    Positive(p, field + ".scale_xyz.x", tr.scale_xyz().x());
    Positive(p, field + ".scale_xyz.y", tr.scale_xyz().y());
    Positive(p, field + ".scale_xyz.z", tr.scale_xyz().z());
  }
  if (tr.has_fit()) {
    const std::string fit_field = field + ".fit";
    p->Check(is_mesh, fit_field, "needs a mesh shape (box, sphere and cylinder are sized in metres)");
    p->Check(!tr.has_scale() && !tr.has_scale_xyz(), fit_field,
             "not with scale or scale_xyz: fit sets the scale");
    const v1::Fit& fit = tr.fit();
    p->Check(fit.has_size() || fit.has_size_xyz(), fit_field, "needs size or size_xyz");
    p->Check(!(fit.has_size() && fit.has_size_xyz()), fit_field, "give size or size_xyz, not both");
    if (fit.has_size()) Positive(p, fit_field + ".size", fit.size());
    if (fit.has_size_xyz()) {
      Positive(p, fit_field + ".size_xyz.x", fit.size_xyz().x());
      Positive(p, fit_field + ".size_xyz.y", fit.size_xyz().y());
      Positive(p, fit_field + ".size_xyz.z", fit.size_xyz().z());
    }
  }
}

}  // namespace mpm
