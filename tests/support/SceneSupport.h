// Helpers the image tests share: scenes from JSON (mesh files imported), the reference's interior
// pixels, base64 for data URIs.
#pragma once

#include "assets/MeshImport.h"
#include "protocol/SceneParser.h"
#include "reference/ReferenceRenderer.h"
#include "support/Differential.h"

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
    std::vector<Problem> problems = importMeshFiles(*r.value);
    if (!problems.empty()) ADD_FAILURE() << problems[0].pointer << ": " << problems[0].detail;
    return *r.value;
}

// The Conformance rule's pixels and the rule itself (support/Differential.h).
using reference::Conformance;
using reference::conformance;
using reference::interiorOf;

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
