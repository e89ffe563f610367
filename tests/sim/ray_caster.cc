#include "ray_caster.h"

#include <algorithm>
#include <cmath>

namespace orchard::sim {
namespace {

constexpr uint32_t kSphereTag = 0u << 30;
constexpr uint32_t kDiscTag = 1u << 30;
constexpr uint32_t kCylinderTag = 2u << 30;
constexpr uint32_t kIndexMask = (1u << 30) - 1;

bool IntersectSphere(const Sphere& s, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                     double t_min, double& t) {
  const Eigen::Vector3d oc = o - s.center;
  const double b = oc.dot(d);
  const double c = oc.squaredNorm() - s.radius * s.radius;
  const double disc = b * b - c;
  if (disc < 0.0) return false;
  const double root = std::sqrt(disc);
  t = -b - root;
  if (t <= t_min) t = -b + root;
  return t > t_min;
}

bool IntersectDisc(const Disc& s, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_min,
                   double& t) {
  const double denom = s.normal.dot(d);
  if (std::abs(denom) < 1e-12) return false;
  t = s.normal.dot(s.center - o) / denom;
  if (t <= t_min) return false;
  return (o + t * d - s.center).squaredNorm() <= s.radius * s.radius;
}

bool IntersectCylinder(const Cylinder& c, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                       double t_min, double& t, Eigen::Vector3d& normal) {
  const Eigen::Vector3d oc = o - c.a;
  const Eigen::Vector3d d_perp = d - d.dot(c.axis) * c.axis;
  const Eigen::Vector3d o_perp = oc - oc.dot(c.axis) * c.axis;
  const double a = d_perp.squaredNorm();
  if (a < 1e-14) return false;
  const double b = o_perp.dot(d_perp);
  const double cc = o_perp.squaredNorm() - c.radius * c.radius;
  const double disc = b * b - a * cc;
  if (disc < 0.0) return false;
  const double root = std::sqrt(disc);
  for (const double candidate : {(-b - root) / a, (-b + root) / a}) {
    if (candidate <= t_min) continue;
    const double along = (oc + candidate * d).dot(c.axis);
    if (along < 0.0 || along > c.length) continue;
    t = candidate;
    normal = (o_perp + candidate * d_perp).normalized();
    return true;
  }
  return false;
}

}  // namespace

RayCaster::RayCaster(const Scene& scene, const Eigen::Vector3d& bounds_min,
                     const Eigen::Vector3d& bounds_max, double cell_m)
    : scene_(scene), cell_(cell_m) {
  min_ = bounds_min;
  max_ = bounds_max;
  const auto grow = [&](const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
    min_ = min_.cwiseMin(lo);
    max_ = max_.cwiseMax(hi);
  };
  for (const Sphere& s : scene.spheres) {
    grow(s.center.array() - s.radius, s.center.array() + s.radius);
  }
  for (const Disc& s : scene.discs) grow(s.center.array() - s.radius, s.center.array() + s.radius);
  for (const Cylinder& c : scene.cylinders) {
    const Eigen::Vector3d b = c.a + c.length * c.axis;
    grow(c.a.cwiseMin(b).array() - c.radius, c.a.cwiseMax(b).array() + c.radius);
  }
  min_.array() -= 1e-3;
  max_.array() += 1e-3;
  dims_ = ((max_ - min_) / cell_).array().ceil().cast<int>().max(1);
  const size_t cells = static_cast<size_t>(dims_.x()) * dims_.y() * dims_.z();
  cell_start_.assign(cells + 1, 0);
  for (int pass = 0; pass < 2; ++pass) {
    const bool count_only = pass == 0;
    if (!count_only) {
      for (size_t i = 0; i < cells; ++i) cell_start_[i + 1] += cell_start_[i];
      items_.resize(cell_start_[cells]);
    }
    for (size_t i = 0; i < scene.spheres.size(); ++i) {
      const Sphere& s = scene.spheres[i];
      Insert(kSphereTag | static_cast<uint32_t>(i), s.center.array() - s.radius,
             s.center.array() + s.radius, count_only);
    }
    for (size_t i = 0; i < scene.discs.size(); ++i) {
      const Disc& s = scene.discs[i];
      Insert(kDiscTag | static_cast<uint32_t>(i), s.center.array() - s.radius,
             s.center.array() + s.radius, count_only);
    }
    for (size_t i = 0; i < scene.cylinders.size(); ++i) {
      const Cylinder& c = scene.cylinders[i];
      const Eigen::Vector3d b = c.a + c.length * c.axis;
      Insert(kCylinderTag | static_cast<uint32_t>(i), c.a.cwiseMin(b).array() - c.radius,
             c.a.cwiseMax(b).array() + c.radius, count_only);
    }
  }
  // The fill pass advanced every start by its count: shift back.
  for (size_t i = cells; i > 0; --i) cell_start_[i] = cell_start_[i - 1];
  cell_start_[0] = 0;
  ComputeEmptyDistance();
}

// Two-pass chamfer transform over the 26-neighbourhood: exact for the Chebyshev metric.
void RayCaster::ComputeEmptyDistance() {
  const int nx = dims_.x(), ny = dims_.y(), nz = dims_.z();
  empty_distance_.assign(cell_start_.size() - 1, 255);
  for (size_t i = 0; i + 1 < cell_start_.size(); ++i) {
    if (cell_start_[i + 1] > cell_start_[i]) empty_distance_[i] = 0;
  }
  const auto at = [&](int x, int y, int z) -> uint8_t& {
    return empty_distance_[(static_cast<size_t>(z) * ny + y) * nx + x];
  };
  const auto relax = [&](int x, int y, int z, int sign) {
    uint8_t& d = at(x, y, z);
    for (int dz = -1; dz <= 1; ++dz) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const int order = dz * 9 + dy * 3 + dx;
          if (order * sign >= 0) continue;  // only neighbours already visited in this pass
          const int qx = x + dx, qy = y + dy, qz = z + dz;
          if (qx < 0 || qy < 0 || qz < 0 || qx >= nx || qy >= ny || qz >= nz) continue;
          const int candidate = at(qx, qy, qz) + 1;
          if (candidate < d) d = static_cast<uint8_t>(candidate);
        }
      }
    }
  };
  for (int z = 0; z < nz; ++z)
    for (int y = 0; y < ny; ++y)
      for (int x = 0; x < nx; ++x) relax(x, y, z, 1);
  for (int z = nz - 1; z >= 0; --z)
    for (int y = ny - 1; y >= 0; --y)
      for (int x = nx - 1; x >= 0; --x) relax(x, y, z, -1);
}

void RayCaster::Insert(uint32_t item, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                       bool count_only) {
  const Eigen::Vector3i a =
      ((lo - min_) / cell_).array().floor().cast<int>().max(0).min((dims_.array() - 1));
  const Eigen::Vector3i b =
      ((hi - min_) / cell_).array().floor().cast<int>().max(0).min((dims_.array() - 1));
  for (int z = a.z(); z <= b.z(); ++z) {
    for (int y = a.y(); y <= b.y(); ++y) {
      for (int x = a.x(); x <= b.x(); ++x) {
        const size_t cell = (static_cast<size_t>(z) * dims_.y() + y) * dims_.x() + x;
        if (count_only) {
          ++cell_start_[cell + 1];
        } else {
          items_[cell_start_[cell]++] = item;
        }
      }
    }
  }
}

bool RayCaster::TestItem(uint32_t item, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                         double t_min, Hit& best) const {
  const uint32_t index = item & kIndexMask;
  double t = 0.0;
  switch (item & ~kIndexMask) {
    case kSphereTag: {
      const Sphere& s = scene_.spheres[index];
      if (!IntersectSphere(s, o, d, t_min, t) || t >= best.t) return false;
      best.t = t;
      best.material = Material::kFruit;
      best.index = static_cast<int>(index);
      best.normal = (o + t * d - s.center) / s.radius;
      return true;
    }
    case kDiscTag: {
      const Disc& s = scene_.discs[index];
      if (!IntersectDisc(s, o, d, t_min, t) || t >= best.t) return false;
      best.t = t;
      best.material = Material::kLeaf;
      best.index = static_cast<int>(index);
      best.normal = s.normal.dot(d) < 0.0 ? s.normal : Eigen::Vector3d(-s.normal);
      return true;
    }
    default: {
      const Cylinder& c = scene_.cylinders[index];
      Eigen::Vector3d normal;
      if (!IntersectCylinder(c, o, d, t_min, t, normal) || t >= best.t) return false;
      best.t = t;
      best.material = c.material;
      best.index = static_cast<int>(index);
      best.normal = normal;
      return true;
    }
  }
}

Hit RayCaster::Cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double t_min,
                    double t_max) const {
  Hit best;
  best.t = t_max;
  // Ground plane z = 0, seen from above.
  if (direction.z() < 0.0 && origin.z() > 0.0) {
    const double t = -origin.z() / direction.z();
    if (t > t_min && t < best.t) {
      best.t = t;
      best.material = Material::kGround;
      best.normal = Eigen::Vector3d::UnitZ();
    }
  }
  // Clip to the grid box.
  double t0 = t_min;
  double t1 = best.t;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(direction[i]) < 1e-15) {
      if (origin[i] < min_[i] || origin[i] > max_[i]) return best;
      continue;
    }
    double ta = (min_[i] - origin[i]) / direction[i];
    double tb = (max_[i] - origin[i]) / direction[i];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  if (t0 > t1) return best;
  Eigen::Vector3i cell;
  Eigen::Vector3i step;
  Eigen::Vector3d t_next;
  Eigen::Vector3d t_delta;
  Eigen::Vector3d inverse;
  for (int i = 0; i < 3; ++i) {
    inverse[i] = direction[i] != 0.0 ? 1.0 / direction[i] : 0.0;
    step[i] = direction[i] > 0.0 ? 1 : (direction[i] < 0.0 ? -1 : 0);
    t_delta[i] =
        step[i] != 0 ? cell_ * std::abs(inverse[i]) : std::numeric_limits<double>::infinity();
  }
  const double inverse_cell = 1.0 / cell_;
  const auto enter = [&](double t) {
    for (int i = 0; i < 3; ++i) {
      const double p = origin[i] + t * direction[i];
      cell[i] =
          std::clamp(static_cast<int>(std::floor((p - min_[i]) * inverse_cell)), 0, dims_[i] - 1);
      t_next[i] = step[i] == 0
                      ? std::numeric_limits<double>::infinity()
                      : (min_[i] + (cell[i] + (step[i] > 0)) * cell_ - origin[i]) * inverse[i];
    }
  };
  enter(t0);
  double t_here = t0;
  while (true) {
    const size_t index =
        (static_cast<size_t>(cell.z()) * dims_.y() + cell.y()) * dims_.x() + cell.x();
    const int empty = empty_distance_[index];
    if (empty >= 2) {
      // Every cell within empty - 1 steps is empty: jump over them.
      t_here += (empty - 1) * cell_;
      if (t_here > t1) break;
      enter(t_here);
      continue;
    }
    for (uint32_t k = cell_start_[index]; k < cell_start_[index + 1]; ++k) {
      TestItem(items_[k], origin, direction, t_min, best);
    }
    int axis = 0;
    if (t_next[1] < t_next[axis]) axis = 1;
    if (t_next[2] < t_next[axis]) axis = 2;
    const double cell_exit = t_next[axis];
    if (best.t <= cell_exit || cell_exit > t1) break;
    cell[axis] += step[axis];
    if (cell[axis] < 0 || cell[axis] >= dims_[axis]) break;
    t_here = cell_exit;
    t_next[axis] += t_delta[axis];
  }
  return best;
}

}  // namespace orchard::sim
