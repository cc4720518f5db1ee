#include "core/math/transform.h"

#include <cmath>

namespace lancer {

Transform::Transform() : m_{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1} { updateInverse(); }

Transform::Transform(const std::array<double, 16>& rowMajor) : m_(rowMajor) { updateInverse(); }

Transform Transform::translate(const Vec3d& t) {
  return Transform({1, 0, 0, t.x, 0, 1, 0, t.y, 0, 0, 1, t.z, 0, 0, 0, 1});
}

Transform Transform::scale(const Vec3d& s) {
  return Transform({s.x, 0, 0, 0, 0, s.y, 0, 0, 0, 0, s.z, 0, 0, 0, 0, 1});
}

Transform Transform::rotate(const Vec3d& axis, double degrees) {
  Vec3d a = normalize(axis);
  double theta = degrees * M_PI / 180.0;
  double s = std::sin(theta), c = std::cos(theta), k = 1 - c;
  // Rodrigues' rotation matrix.
  return Transform({a.x * a.x * k + c, a.x * a.y * k - a.z * s, a.x * a.z * k + a.y * s, 0,
                    a.y * a.x * k + a.z * s, a.y * a.y * k + c, a.y * a.z * k - a.x * s, 0,
                    a.z * a.x * k - a.y * s, a.z * a.y * k + a.x * s, a.z * a.z * k + c, 0,
                    0, 0, 0, 1});
}

Transform Transform::operator*(const Transform& b) const {
  std::array<double, 16> r{};
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      for (int k = 0; k < 4; ++k) r[i * 4 + j] += m_[i * 4 + k] * b.m_[k * 4 + j];
  return Transform(r);
}

Vec3d Transform::point(const Vec3d& p) const {
  return {m_[0] * p.x + m_[1] * p.y + m_[2] * p.z + m_[3],
          m_[4] * p.x + m_[5] * p.y + m_[6] * p.z + m_[7],
          m_[8] * p.x + m_[9] * p.y + m_[10] * p.z + m_[11]};
}

Vec3d Transform::vector(const Vec3d& v) const {
  return {m_[0] * v.x + m_[1] * v.y + m_[2] * v.z, m_[4] * v.x + m_[5] * v.y + m_[6] * v.z,
          m_[8] * v.x + m_[9] * v.y + m_[10] * v.z};
}

Vec3d Transform::normal(const Vec3d& n) const {
  // (M^-1)^T n: column i of the inverse dotted with n.
  const auto& v = inv3_;
  return {v[0] * n.x + v[3] * n.y + v[6] * n.z, v[1] * n.x + v[4] * n.y + v[7] * n.z,
          v[2] * n.x + v[5] * n.y + v[8] * n.z};
}

Transform Transform::inverse() const {
  const auto& v = inv3_;
  Vec3d t{m_[3], m_[7], m_[11]};
  Vec3d it{-(v[0] * t.x + v[1] * t.y + v[2] * t.z), -(v[3] * t.x + v[4] * t.y + v[5] * t.z),
           -(v[6] * t.x + v[7] * t.y + v[8] * t.z)};
  return Transform({v[0], v[1], v[2], it.x, v[3], v[4], v[5], it.y, v[6], v[7], v[8], it.z, 0, 0, 0, 1});
}

double Transform::determinant() const {
  const auto& m = m_;
  return m[0] * (m[5] * m[10] - m[6] * m[9]) - m[1] * (m[4] * m[10] - m[6] * m[8]) +
         m[2] * (m[4] * m[9] - m[5] * m[8]);
}

bool Transform::isIdentity() const { return *this == Transform(); }

bool Transform::isSimilarity(double* scaleFactor) const {
  Vec3d c0{m_[0], m_[4], m_[8]}, c1{m_[1], m_[5], m_[9]}, c2{m_[2], m_[6], m_[10]};
  double l0 = length(c0), l1 = length(c1), l2 = length(c2);
  double tol = 1e-9 * std::max(l0, std::max(l1, l2));
  bool ok = std::abs(l0 - l1) <= tol && std::abs(l0 - l2) <= tol && std::abs(dot(c0, c1)) <= tol * l0 &&
            std::abs(dot(c0, c2)) <= tol * l0 && std::abs(dot(c1, c2)) <= tol * l0;
  if (scaleFactor) *scaleFactor = l0;
  return ok && l0 > 0;
}

void Transform::updateInverse() {
  const auto& m = m_;
  double det = determinant();
  double inv = det != 0 ? 1.0 / det : 0.0;
  inv3_ = {(m[5] * m[10] - m[6] * m[9]) * inv, (m[2] * m[9] - m[1] * m[10]) * inv,
           (m[1] * m[6] - m[2] * m[5]) * inv,  (m[6] * m[8] - m[4] * m[10]) * inv,
           (m[0] * m[10] - m[2] * m[8]) * inv, (m[2] * m[4] - m[0] * m[6]) * inv,
           (m[4] * m[9] - m[5] * m[8]) * inv,  (m[1] * m[8] - m[0] * m[9]) * inv,
           (m[0] * m[5] - m[1] * m[4]) * inv};
}

}  // namespace lancer
