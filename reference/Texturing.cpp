#include "Texturing.h"
#include "Ties.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <variant>

namespace trompe::reference {

using glm::dvec3;
using glm::dvec4;

double srgbDecode(double c) {
    return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}

double srgbEncode(double c) {
    return c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1 / 2.4) - 0.055;
}

namespace {

// Texel index i on an axis of n texels under a wrap mode; −1: the border.
int wrapIndex(int i, int n, Wrap w) {
    switch (w) {
    case Wrap::Repeat:
        return ((i % n) + n) % n;
    case Wrap::MirroredRepeat: {
        int m = ((i % (2 * n)) + 2 * n) % (2 * n);
        return m < n ? m : 2 * n - 1 - m;
    }
    case Wrap::Clamp:
        return std::clamp(i, 0, n - 1);
    case Wrap::ClampToBorder:
        return i < 0 || i >= n ? -1 : i;
    }
    return 0;
}

template <class Colour> TextureTexels procedural(int width, int height, Colour colour) {
    TextureTexels t;
    t.width = width, t.height = height;
    t.rgba.resize(size_t(width) * height * 4);
    for (int y = 0; y < height; ++y) // y counted from t = 0
        for (int x = 0; x < width; ++x) {
            std::array<double, 3> c = colour(x, y);
            float* p = t.rgba.data() + (size_t(y) * width + x) * 4;
            p[0] = float(c[0]), p[1] = float(c[1]), p[2] = float(c[2]), p[3] = 1;
        }
    return t;
}

} // namespace

Expected<TextureTexels> texelsOf(const Texture& texture) {
    if (auto* checker = std::get_if<CheckerSource>(&texture.source))
        return procedural(checker->width, checker->height, [&](int x, int y) {
            // colors[(⌊x·cx/W⌋ + ⌊y·cy/H⌋) mod 2]
            long cell = long(std::floor(double(x) * checker->cellsX / checker->width)) + long(std::floor(double(y) * checker->cellsY / checker->height));
            const Vec3& c = cell % 2 ? checker->color1 : checker->color0;
            return std::array<double, 3>{c[0], c[1], c[2]};
        });
    if (auto* grid = std::get_if<UvGridSource>(&texture.source))
        return procedural(grid->width, grid->height, [&](int x, int y) {
            // (⌊8x/W⌋/7, ⌊8y/H⌋/7, 0.5), black where x mod (W/8) = 0 or y mod (H/8) = 0 (integer division)
            int cellW = grid->width / 8, cellH = grid->height / 8;
            bool line = (cellW == 0 || x % cellW == 0) || (cellH == 0 || y % cellH == 0);
            if (line) return std::array<double, 3>{0, 0, 0};
            return std::array<double, 3>{std::floor(8.0 * x / grid->width) / 7, std::floor(8.0 * y / grid->height) / 7, 0.5};
        });
    return decodeTexture(texture);
}

dvec4 sampleTexture(const Texture& tex, const TextureTexels& t, double u, double v, bool srgb) {
    auto texel = [&](int x, int y) {
        int i = wrapIndex(x, t.width, tex.wrapS), j = wrapIndex(y, t.height, tex.wrapT);
        if (i < 0 || j < 0) return dvec4(tex.borderColor[0], tex.borderColor[1], tex.borderColor[2], tex.borderColor[3]);
        auto c = t.at(i, j);
        dvec4 out(c[0], c[1], c[2], c[3]);
        if (srgb && t.encoded()) out = dvec4(srgbDecode(out.r), srgbDecode(out.g), srgbDecode(out.b), out.a);
        return out;
    };
    double x = u * t.width, y = v * t.height;
    if (tex.filter == Filter::Nearest) {
        // The texel is chosen by u and v: a perturbation of 10⁻⁵ moves x by 10⁻⁵·W texels.
        noteTie(x, std::round(x), tieTolerance * t.width);
        noteTie(y, std::round(y), tieTolerance * t.height);
        return texel(int(std::floor(x)), int(std::floor(y)));
    }
    double fx = x - 0.5, fy = y - 0.5;
    int x0 = int(std::floor(fx)), y0 = int(std::floor(fy));
    double ax = fx - x0, ay = fy - y0;
    return (1 - ax) * (1 - ay) * texel(x0, y0) + ax * (1 - ay) * texel(x0 + 1, y0) + (1 - ax) * ay * texel(x0, y0 + 1) + ax * ay * texel(x0 + 1, y0 + 1);
}

bool mappingTie(const UvMapping& mapping, const dvec3& n) {
    double l = glm::length(n);
    if (l == 0) return false;
    dvec3 a = glm::abs(n / l);
    double along = a[mapping.axis == Axis::X ? 0 : mapping.axis == Axis::Y ? 1 : 2];
    bool capTie = std::fabs(along - std::sqrt(0.5)) <= tieTolerance;
    double hi = std::max({a.x, a.y, a.z}), mid = a.x + a.y + a.z - hi - std::min({a.x, a.y, a.z});
    bool faceTie = hi - mid <= tieTolerance;
    return mapping.type == UvMappingType::Box ? faceTie : capTie || (along > std::sqrt(0.5) && faceTie);
}

} // namespace trompe::reference
