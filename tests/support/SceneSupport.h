// Helpers the image tests share: scenes from JSON (mesh files imported), the reference's interior
// pixels, base64 for data URIs.
#pragma once

#include "protocol/SceneParser.h"
#include "renderer/MeshImport.h"
#include "renderer/reference/ReferenceRenderer.h"

#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <sstream>
#include <string>

namespace trompe::testing {

// The scene, with mesh files imported; a test failure (and an empty scene) if it is not valid.
inline Scene sceneFrom(const std::string& json) {
    ParseResult r = parseScene(json);
    if (!r.ok()) ADD_FAILURE() << json.substr(0, 300) << "\n" << r.problems[0].pointer << ": " << r.problems[0].detail;
    if (!r.ok()) return Scene{};
    std::vector<Problem> problems = importMeshFiles(*r.scene);
    if (!problems.empty()) ADD_FAILURE() << problems[0].pointer << ": " << problems[0].detail;
    return *r.scene;
}

// Pixels whose 3×3 neighbourhood the reference covers with one triangle (or, when !sameTriangle,
// one object): where the format's Conformance paragraph applies.
inline std::function<bool(int, int)> interiorOf(const reference::Result& ref, bool sameTriangle) {
    return [&ref, sameTriangle](int x, int y) {
        int W = ref.image.width, H = ref.image.height;
        int64_t id = ref.triangle[size_t(y) * W + x];
        if (id < 0) return false;
        for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
                int qx = x + dx, qy = y + dy;
                if (qx < 0 || qy < 0 || qx >= W || qy >= H) return false;
                int64_t q = ref.triangle[size_t(qy) * W + qx];
                if (q < 0 || (sameTriangle ? q != id : (q >> 32) != (id >> 32))) return false;
            }
        return true;
    };
}

// The format's Conformance rule, as the tests apply it: at pixels whose 3×3 neighbourhood the
// reference covers with one triangle (or, where !oneTriangle, one object: for modes continuous
// across a smooth mesh's edges, so that finely tessellated meshes keep pixels to compare) and
// `include` holds, a render conforms where every channel
// lies within `levels` of the reference's accepted range [low, high] (the exact value anywhere
// within 0.02 pixel of the centre); pixels where a discrete choice was within 10⁻⁵ of a tie are
// counted in `ties` and not compared.
struct Conformance {
    size_t pixels = 0, over = 0, ties = 0;
    int worst = 0; // levels beyond the accepted range, over all compared pixels
};

inline Conformance conformance(const Image& actual, const reference::Result& ref, bool oneTriangle = true, int levels = 1,
                               const std::function<bool(int, int)>& include = nullptr) {
    Conformance c;
    auto interior = interiorOf(ref, oneTriangle);
    const int W = actual.width, H = actual.height, n = actual.channels;
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            if (!interior(x, y) || (include && !include(x, y))) continue;
            size_t p = size_t(y) * W + x;
            if (ref.tie[p]) {
                ++c.ties;
                continue;
            }
            ++c.pixels;
            int beyond = 0;
            for (int k = 0; k < n; ++k) {
                int v = actual.at(x, y)[k], lo = ref.low[p * n + k], hi = ref.high[p * n + k];
                beyond = std::max({beyond, lo - v, v - hi});
            }
            c.worst = std::max(c.worst, beyond);
            c.over += beyond > levels;
        }
    return c;
}

inline std::string readFile(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

inline std::string base64(const std::string& bytes) {
    static const char* a = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    for (size_t i = 0; i < bytes.size(); i += 3) {
        uint32_t v = uint32_t(uint8_t(bytes[i])) << 16 | (i + 1 < bytes.size() ? uint32_t(uint8_t(bytes[i + 1])) << 8 : 0) |
                     (i + 2 < bytes.size() ? uint32_t(uint8_t(bytes[i + 2])) : 0);
        out += a[v >> 18 & 63];
        out += a[v >> 12 & 63];
        out += i + 1 < bytes.size() ? a[v >> 6 & 63] : '=';
        out += i + 2 < bytes.size() ? a[v & 63] : '=';
    }
    return out;
}

} // namespace trompe::testing
