#include "Transforms.h"

#include "ObjectReader.h"

#include <cmath>

namespace trompe::parsing {

double length(const Vec3& v) {
    return std::hypot(v[0], v[1], v[2]);
}

Vec3 normalized(const Vec3& v) {
    double l = length(v);
    return {v[0] / l, v[1] / l, v[2] / l};
}

Vec3 cross(const Vec3& a, const Vec3& b) {
    return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

Mat4 multiply(const Mat4& a, const Mat4& b) {
    Mat4 c{};
    for (int col = 0; col < 4; ++col)
        for (int row = 0; row < 4; ++row) {
            double s = 0;
            for (int k = 0; k < 4; ++k) s += a[k * 4 + row] * b[col * 4 + k];
            c[col * 4 + row] = s;
        }
    return c;
}

double determinant3(const Mat4& m) {
    return m[0] * (m[5] * m[10] - m[9] * m[6]) - m[4] * (m[1] * m[10] - m[9] * m[2]) + m[8] * (m[1] * m[6] - m[5] * m[2]);
}

Expected<void> checkMatrix(const Mat4& m) {
    Mat4 unit = m;
    for (size_t c = 0; c < 3; ++c) {
        double l = std::hypot(m[c * 4], m[c * 4 + 1], m[c * 4 + 2]);
        if (l > 0 && (l < Limits::minLength || l > Limits::maxLength))
            return unexpected("column " + std::to_string(c) + " has length " + formatNumber(l) + ", beyond 1e-30..1e30 (the GPU renders in float)");
        for (int k = 0; k < 3; ++k) unit[c * 4 + k] = l > 0 ? m[c * 4 + k] / l : 0;
    }
    if (std::hypot(m[12], m[13], m[14]) > Limits::maxLength) return unexpected("its translation is beyond 1e30 (the GPU renders in float)");
    if (!(std::fabs(determinant3(unit)) > 0)) return unexpected("the matrix is singular (determinant " + formatNumber(determinant3(m)) + ")");
    return {};
}

Mat4 rotation(const Vec3& axis, double degrees) {
    double a = degrees * M_PI / 180.0, c = std::cos(a), s = std::sin(a), t = 1 - c;
    double x = axis[0], y = axis[1], z = axis[2];
    // glRotate, column-major
    return {t * x * x + c,
            t * x * y + s * z,
            t * x * z - s * y,
            0,
            t * x * y - s * z,
            t * y * y + c,
            t * y * z + s * x,
            0,
            t * x * z + s * y,
            t * y * z - s * x,
            t * z * z + c,
            0,
            0,
            0,
            0,
            1};
}

Mat4 rotationFromQuaternion(const Vec4& q) {
    double x = q[0], y = q[1], z = q[2], w = q[3];
    return {1 - 2 * (y * y + z * z),
            2 * (x * y + z * w),
            2 * (x * z - y * w),
            0,
            2 * (x * y - z * w),
            1 - 2 * (x * x + z * z),
            2 * (y * z + x * w),
            0,
            2 * (x * z + y * w),
            2 * (y * z - x * w),
            1 - 2 * (x * x + y * y),
            0,
            0,
            0,
            0,
            1};
}

} // namespace trompe::parsing
