// The vector and matrix arithmetic the scene's transforms need (internal to protocol/), in
// double precision, column-major as GL's.
#pragma once

#include "Expected.h"
#include "Scene.h"

#include <string>

namespace trompe::parsing {

// hypot: no overflow for 1e300, no underflow for 1e-300 (a direction that small is still one).
double length(const Vec3& v);
Vec3 normalized(const Vec3& v);
Vec3 cross(const Vec3& a, const Vec3& b);

constexpr Mat4 identityMatrix{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};

Mat4 multiply(const Mat4& a, const Mat4& b);
double determinant3(const Mat4& m);
// Whether a matrix's 3×3 part is usable, or its problem: a column outside the float range, or
// singular, judged on unit columns (diag(1e-20) has determinant 1e-60 and is fine; dependent
// columns are not).
Expected<void> checkMatrix(const Mat4& m);
// glRotate's matrix: `degrees` about the unit `axis`.
Mat4 rotation(const Vec3& axis, double degrees);
// The rotation of a unit quaternion (x, y, z, w).
Mat4 rotationFromQuaternion(const Vec4& q);

} // namespace trompe::parsing
