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

// POST /v1/compare: {"expected": <PNG data URI or scene>, "actual": <PNG data URI, or an array of
// submissions>, "metrics": [...], "heatmap": false, "legend": false, "threshold": 8/255, "mask": false,
// "objects": false, "pass": {...}}. A scene's problems point under /expected.
enum class CompareMetric { Rmse, Psnr, Ssim, MaxAbs, MeanAbs, TolerantMeanAbs, PixelsOver };

// A pass condition of a comparison (its "pass" object): the named quantity within [min, max], either
// bound optional. The quantities are the metrics and pixels_over_fraction (pixels_over / pixels).
struct PassCondition {
    std::string quantity;
    std::optional<double> min, max;
};

// One image to score: "actual" itself, or one entry of its array ({"id", "png"} or a PNG alone).
struct Submission {
    std::string id;      // the entry's "id", else its index
    std::string png;     // a data:image/png;base64, URI
    std::string pointer; // "/actual", "/actual/3" or "/actual/3/png": where its problems point
};

// Which pixels count: all; the reference's object pixels (true); those a mask PNG is white at; or
// those of some objects (by the reference scene's single-sample object pass).
enum class MaskKind { None, Coverage, Png, Objects };

// Submissions in one request, at most: a class, not a school.
constexpr size_t maxSubmissions = 256;

struct CompareRequest {
    std::optional<Scene> expectedScene; // or
    std::string expectedPng;            // a data:image/png;base64, URI
    std::vector<Submission> submissions;
    bool several = false; // "actual" was an array: the answer lists them under "submissions"
    std::vector<CompareMetric> metrics{CompareMetric::Rmse,      CompareMetric::Psnr,    CompareMetric::Ssim,
                                       CompareMetric::MaxAbs,    CompareMetric::MeanAbs, CompareMetric::TolerantMeanAbs,
                                       CompareMetric::PixelsOver};
    bool heatmap = false;
    double threshold = 8.0 / 255; // pixels_over: a pixel counts when a channel differs by more
    MaskKind mask = MaskKind::None; // only some pixels (see protocol/README.md)
    std::string maskPng;            // MaskKind::Png: a data:image/png;base64, URI, the reference's size
    std::vector<uint32_t> maskObjects; // MaskKind::Objects: indices into expectedScene->objects, sorted, unique
    bool perObject = false;            // "objects": scores per object of the reference scene
    bool legend = false;               // the heatmap's legend
    std::vector<PassCondition> pass; // with any, the answer has a verdict; the metrics they name are computed
    std::vector<PassCondition> objectPass; // conditions each visible object of the reference must meet (implies perObject)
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
