// Turns a request body into a validated Scene, or into every problem found, each with its JSON Pointer.
#pragma once

#include "JsonScan.h"
#include "Scene.h"

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace trompe {

struct Problem {
    std::string pointer; // RFC 6901
    std::string detail;
};

struct ParseResult {
    // 0 when `scene` is set; 400 (not JSON) or 422 (JSON, but not a valid scene) otherwise.
    int status = 0;
    std::optional<Scene> scene;
    std::vector<Problem> problems;    // in document order
    std::optional<size_t> byteOffset; // 400 only: where the JSON went wrong
    bool overBudget = false;          // 422 for the ParseBudget, not for the scene's content

    bool ok() const { return status == 0; }
};

// What a document may cost before it is built: past `maxValues` JSON values it is a 422 (pointing
// at the top-level member that holds the most), found by one scan of the bytes, before any DOM
// is allocated. The service derives it from --max-scene-memory; the default is no limit.
struct ParseBudget {
    size_t maxValues = SIZE_MAX;
};

[[nodiscard]] ParseResult parseScene(std::string_view body, const ParseBudget& budget = {});

// The budget's problem alone (one scan of the bytes, no parse): what parseScene and
// parseCompareRequest check first, for a caller that must refuse a large body cheaply.
[[nodiscard]] std::optional<Problem> overParseBudget(std::string_view body, const ParseBudget& budget);
// The same for a count already made (JsonScan.h); `partial`: made on the part of the body read so far.
[[nodiscard]] std::optional<Problem> overParseBudget(const ValueCount& count, const ParseBudget& budget, bool partial);

// POST /v1/compare: {"expected": <PNG data URI or scene>, "actual": <PNG data URI>, "metrics": [...],
// "heatmap": false, "threshold": 8/255, "mask": false}. A scene's problems point under /expected.
enum class CompareMetric { Rmse, Psnr, Ssim, MaxAbs, MeanAbs, TolerantMeanAbs, PixelsOver };

// A pass condition of a comparison (its "pass" object): the named quantity within [min, max], either
// bound optional. The quantities are the metrics and pixels_over_fraction (pixels_over / pixels).
struct PassCondition {
    std::string quantity;
    std::optional<double> min, max;
};

struct CompareRequest {
    std::optional<Scene> expectedScene; // or
    std::string expectedPng;            // a data:image/png;base64, URI
    std::string actualPng;              // a data:image/png;base64, URI
    std::vector<CompareMetric> metrics{CompareMetric::Rmse,      CompareMetric::Psnr,    CompareMetric::Ssim,
                                       CompareMetric::MaxAbs,    CompareMetric::MeanAbs, CompareMetric::TolerantMeanAbs,
                                       CompareMetric::PixelsOver};
    bool heatmap = false;
    double threshold = 8.0 / 255; // pixels_over: a pixel counts when a channel differs by more
    bool mask = false;            // only object pixels (see protocol/README.md)
    std::vector<PassCondition> pass; // with any, the answer has a verdict; the metrics they name are computed
};

struct CompareParseResult {
    int status = 0; // as ParseResult
    std::optional<CompareRequest> request;
    std::vector<Problem> problems;
    std::optional<size_t> byteOffset;
    bool overBudget = false;

    bool ok() const { return status == 0; }
};

[[nodiscard]] CompareParseResult parseCompareRequest(std::string_view body, const ParseBudget& budget = {});

// The scene with every default written out, as canonical JSON text (sorted keys; large arrays and
// file contents by digest): what the ETag hashes (protocol/CanonicalScene.cpp).
std::string canonicalSceneJson(const Scene& scene);

// Triangles a mesh will have once built (SCENE-FORMAT.md's tessellations), without building it;
// 0 for a mesh file, whose triangles are known once it is read.
size_t triangleCountOf(const Mesh& mesh);

// RFC 6901 escaping of one reference token.
std::string escapePointerToken(std::string_view token);

} // namespace trompe
