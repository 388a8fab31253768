// POST /v1/compare's request: parsed and checked like a scene, every problem at its pointer.
#pragma once

#include "SceneParser.h"

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace trompe {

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
    double threshold = 8.0 / 255;          // pixels_over: a pixel counts when a channel differs by more
    MaskKind mask = MaskKind::None;        // only some pixels (see protocol/README.md)
    std::string maskPng;                   // MaskKind::Png: a data:image/png;base64, URI, the reference's size
    std::vector<uint32_t> maskObjects;     // MaskKind::Objects: indices into expectedScene->objects, sorted, unique
    bool perObject = false;                // "objects": scores per object of the reference scene
    bool legend = false;                   // the heatmap's legend
    std::vector<PassCondition> pass;       // with any, the answer has a verdict; the metrics they name are computed
    std::vector<PassCondition> objectPass; // conditions each visible object of the reference must meet (implies perObject)
};

using CompareParseResult = Parsed<CompareRequest>;

[[nodiscard]] CompareParseResult parseCompareRequest(std::string_view body, const ParseBudget& budget = {});

} // namespace trompe
