#include "geometry/plane_fit.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <stdexcept>

namespace zipfab::geometry {

FittedPlane PlaneFit::fit(const std::vector<Vec3>& points) {
  if (points.size() < 3) throw std::invalid_argument("PlaneFit: a plane needs three points");
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& p : points) centroid += Eigen::Vector3d(p.x, p.y, p.z);
  centroid /= static_cast<double>(points.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const auto& p : points) {
    const Eigen::Vector3d d = Eigen::Vector3d(p.x, p.y, p.z) - centroid;
    scatter += d * d.transpose();
  }
  // Eigenvalues in increasing order: the first eigenvector is the normal; a second eigenvalue
  // of (nearly) zero means the points lie on one line and any plane through it fits.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(scatter);
  if (solver.info() != Eigen::Success) throw std::invalid_argument("PlaneFit: no solution");
  const Eigen::Vector3d spread = solver.eigenvalues();
  if (spread(1) <= 1e-12 * std::max(1.0, spread(2)))
    throw std::invalid_argument("PlaneFit: the points lie on one line");
  const Eigen::Vector3d normal = solver.eigenvectors().col(0).normalized();

  FittedPlane plane;
  plane.point = {centroid.x(), centroid.y(), centroid.z()};
  plane.normal = {normal.x(), normal.y(), normal.z()};
  double sum_squares = 0;
  for (const auto& p : points) {
    const double distance = std::abs(normal.dot(Eigen::Vector3d(p.x, p.y, p.z) - centroid));
    plane.max_distance = std::max(plane.max_distance, distance);
    sum_squares += distance * distance;
  }
  plane.rms_distance = std::sqrt(sum_squares / static_cast<double>(points.size()));
  return plane;
}

}  // namespace zipfab::geometry
