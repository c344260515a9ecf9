#include "surface/mesher.h"

#include <omp.h>

#include <algorithm>
#include <cmath>

#include "surface/thread_offsets.h"

namespace mpm {
namespace {

constexpr std::size_t kMinParallelParticles = 16384;  // fewer: the group sort runs on one thread

}  // namespace

std::vector<double> GroupSpacing(std::span<const Real> volume, std::span<const std::uint16_t> group,
                                 int group_count) {
  std::vector<double> sum(std::max(group_count, 0), 0.0), count(sum.size(), 0.0);
  const std::size_t n = std::min(volume.size(), group.size());
  for (std::size_t p = 0; p < n; ++p)
    if (group[p] < group_count) sum[group[p]] += volume[p], count[group[p]] += 1;
  for (std::size_t g = 0; g < sum.size(); ++g) sum[g] = count[g] > 0 ? std::cbrt(sum[g] / count[g]) : 0;
  return sum;
}

Mesher::Mesher(const Vec3& domain_extent, const MesherOptions& options)
    : options_(options), extent_(domain_extent) {
  options_.resolution = std::max(1, options_.resolution);
  options_.iso_level = std::max(options_.iso_level, 1e-9);
  options_.iso = std::max(options_.iso, 1e-9);
  options_.radius = std::max(options_.radius, 1e-3);
  const Real h = domain_extent.maxCoeff() / Real(options_.resolution);
  int reach = 1;
  if (options_.kernel != SurfaceKernel::kSeed) {
    // phi reaches 3.5 a beyond the particles (kParticles), or the longest ellipsoid radius
    // R * kMaxStretch^(2/3) (kAnisotropic); particles may sit on the domain's faces.
    double widest = 0;
    const int groups = std::max<int>(1, static_cast<int>(options_.group_spacing.size()));
    for (int g = 0; g < groups; ++g) widest = std::max(widest, options_.radius * GroupSpacingFor(g, h));
    const double factor = options_.kernel == SurfaceKernel::kParticles
                              ? 3.5
                              : std::pow(AnisotropyEstimator::kMaxStretch, 2.0 / 3.0);
    reach = static_cast<int>(std::ceil(factor * widest / double(h))) + 1;
  }
  field_.ConfigureCellSize(domain_extent, h, reach);
}

double Mesher::GroupSpacingFor(int g, Real h) const {
  if (g >= 0 && g < static_cast<int>(options_.group_spacing.size()) && options_.group_spacing[g] > 0)
    return options_.group_spacing[g];
  return options_.particle_spacing > 0 ? options_.particle_spacing : double(h);
}

double Mesher::GroupSpacing(int g) const { return GroupSpacingFor(g, field_.cell_size()); }

bool Mesher::BuildOne(std::span<const Vec3> positions, std::span<const std::uint32_t> indices,
                      int group, SurfaceMesh* mesh, const CancelFn& cancelled) {
  if (Interrupted(cancelled)) return false;
  const double t0 = omp_get_wtime();
  double t1 = t0;
  float iso = static_cast<float>(options_.iso_level);
  double tr = t0;
  if (options_.kernel == SurfaceKernel::kSeed) {
    if (!field_.Splat(positions, indices, cancelled)) return false;
    t1 = tr = omp_get_wtime();
  } else if (options_.kernel == SurfaceKernel::kAnisotropic) {
    const double s = GroupSpacing(group);
    anisotropy_.Estimate(positions, indices, options_.radius * s, &ellipsoids_);
    tr = omp_get_wtime();
    if (!field_.SplatEllipsoids(positions, indices, ellipsoids_, static_cast<float>(s * s * s), cancelled))
      return false;
    t1 = omp_get_wtime();
    iso = static_cast<float>(options_.iso);
  } else {
    // Volume fraction: each particle's volume s^3 over the kernel grid's cell a^3.
    const std::size_t slot = std::size_t(std::max(group, 0));
    if (kernel_.size() <= slot) kernel_.resize(slot + 1);
    DensityField& coarse = kernel_[slot];
    coarse.ConfigureCellSize(extent_, Real(options_.radius * GroupSpacing(group)));
    const float scale = static_cast<float>(1 / (options_.radius * options_.radius * options_.radius));
    if (!coarse.SplatInOrder(positions, indices, cancelled, scale)) return false;
    t1 = omp_get_wtime();
    iso = static_cast<float>(options_.iso);
    if (!field_.Resample(coarse, iso, cancelled)) return false;
    tr = omp_get_wtime();
  }
  const double t_mc = std::max(t1, tr);
  if (!marching_cubes_.Extract(field_, iso, mesh, cancelled, options_.kernel == SurfaceKernel::kSeed))
    return false;
  const double t2 = omp_get_wtime();
  if (!smoother_.Smooth(options_.smoothing_iterations, static_cast<float>(options_.taubin_lambda),
                        static_cast<float>(options_.taubin_mu), mesh, cancelled))
    return false;
  const double t3 = omp_get_wtime();
  if (options_.kernel == SurfaceKernel::kAnisotropic) {
    times_.resample += tr - t0;  // the kernels
    times_.splat += t1 - tr;
  } else {
    times_.splat += t1 - t0;
    times_.resample += tr - t1;
  }
  times_.marching_cubes += t2 - t_mc;
  times_.smoothing += t3 - t2;
  return true;
}

Status Mesher::Build(std::span<const Vec3> positions, SurfaceMesh* mesh, const CancelFn& cancelled) {
  times_ = MesherTimes();
  if (BuildOne(positions, {}, -1, mesh, cancelled)) return Status::Ok();
  mesh->Clear();
  return CancelledError("cancelled while meshing");
}

Status Mesher::BuildGroups(std::span<const Vec3> positions, std::span<const std::uint16_t> group,
                           int group_count, std::vector<SurfaceMesh>* meshes,
                           const CancelFn& cancelled) {
  times_ = MesherTimes();
  group_count = std::max(group_count, 0);
  meshes->resize(group_count);
  const double t0 = omp_get_wtime();
  // Stable parallel counting sort of particle indices by group: each thread takes one
  // contiguous chunk, offsets run group-major, thread-minor.
  const std::size_t n = std::min(positions.size(), group.size());
  by_group_.resize(n);
  group_begin_.assign(group_count + 1, 0);
  group_counts_.resize(std::size_t(omp_get_max_threads()) * group_count);
#pragma omp parallel if (n >= kMinParallelParticles)
  {
    const int t = omp_get_thread_num(), nt = omp_get_num_threads();
    const std::size_t begin = n * t / nt, end = n * (t + 1) / nt;
    std::uint32_t* count = group_counts_.data() + std::size_t(t) * group_count;
    std::fill(count, count + group_count, 0u);
    for (std::size_t p = begin; p < end; ++p)
      if (group[p] < group_count) ++count[group[p]];
#pragma omp barrier
#pragma omp single
    CountsToOffsets(group_counts_.data(), nt, group_count, group_begin_.data());
    for (std::size_t p = begin; p < end; ++p)
      if (group[p] < group_count) by_group_[count[group[p]]++] = static_cast<std::uint32_t>(p);
  }
  times_.group_sort = omp_get_wtime() - t0;
  for (int g = 0; g < group_count; ++g) {
    SurfaceMesh& mesh = (*meshes)[g];
    const std::uint32_t b = group_begin_[g], e = group_begin_[g + 1];
    if (b == e) {
      mesh.Clear();
      continue;
    }
    if (!BuildOne(positions, std::span<const std::uint32_t>(by_group_.data() + b, e - b), g, &mesh,
                  cancelled)) {
      meshes->clear();  // no partial output
      return CancelledError("cancelled while meshing");
    }
  }
  return Status::Ok();
}

}  // namespace mpm
