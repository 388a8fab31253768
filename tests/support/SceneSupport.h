// Helpers the image tests share: scenes from JSON (mesh files imported), the reference's interior
// pixels, base64 for data URIs.
#pragma once

#include "protocol/SceneParser.h"
#include "renderer/MeshImport.h"
#include "renderer/reference/Differential.h"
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

// The format's Conformance rule (renderer/reference/Differential.h).
using reference::Conformance;
using reference::conformance;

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
