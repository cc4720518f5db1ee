// Affine transforms in double precision: composed from a scene's transform list
// (scale, rotate, translate, matrix), applied to points, vectors and normals.
#pragma once
#include <array>

#include "core/math/vec.h"

namespace lancer {

class Transform {
 public:
  Transform();  // identity
  // Row-major 4x4 acting on column vectors; the last row must be 0 0 0 1.
  explicit Transform(const std::array<double, 16>& rowMajor);

  static Transform translate(const Vec3d& t);
  static Transform scale(const Vec3d& s);
  // Right-handed rotation by `degrees` about `axis` (need not be unit length).
  static Transform rotate(const Vec3d& axis, double degrees);

  // (a * b) applies b first, then a.
  Transform operator*(const Transform& b) const;

  Vec3d point(const Vec3d& p) const;
  Vec3d vector(const Vec3d& v) const;
  // Normals transform by the inverse transpose; the result is not normalised.
  Vec3d normal(const Vec3d& n) const;
  Vec3f point(const Vec3f& p) const { return Vec3f(point(Vec3d(p))); }
  Vec3f vector(const Vec3f& v) const { return Vec3f(vector(Vec3d(v))); }
  Vec3f normal(const Vec3f& n) const { return Vec3f(normal(Vec3d(n))); }

  bool operator==(const Transform& o) const { return m_ == o.m_; }
  Transform inverse() const;  // of an affine transform with non-zero determinant
  double determinant() const;  // of the linear 3x3 part
  bool isIdentity() const;
  // True when the linear part is a rotation times a uniform scale; scaleFactor gets that scale.
  bool isSimilarity(double* scaleFactor = nullptr) const;
  const std::array<double, 16>& matrix() const { return m_; }

 private:
  std::array<double, 16> m_;    // row-major
  std::array<double, 9> inv3_;  // inverse of the linear part, row-major
  void updateInverse();
};

}  // namespace lancer
