// POST /v1/compare in a worker: what a grader runs to score a student's image against a reference.
#include "RenderJob.h"
#include "Router.h"

#include "protocol/JsonText.h"
#include "renderer/ImageMetrics.h"
#include "renderer/MeshImport.h"
#include "renderer/PngCodec.h"
#include "renderer/TextureImage.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>

namespace trompe {

namespace {

using Clock = std::chrono::steady_clock;

JobResult invalid(std::vector<Problem> problems, const char* title = "The comparison request is not valid") {
    JobResult job;
    job.status = 422;
    job.title = title;
    job.problems = std::move(problems);
    return job;
}

// Object pixels: those with alpha > 0 (an RGBA image).
std::vector<uint8_t> maskFromAlpha(const Image& image) {
    std::vector<uint8_t> mask(size_t(image.width) * image.height);
    for (size_t i = 0; i < mask.size(); ++i) mask[i] = image.pixels[i * 4 + 3] > 0;
    return mask;
}

// Images as big as a render may be.
constexpr int maxSide = 8192;
constexpr size_t maxPixels = 16777216;

} // namespace

JobResult runCompare(Renderer& renderer, std::string_view requestJson, const JobLimits& limits) {
    auto start = Clock::now();
    CompareParseResult parsed = parseCompareRequest(requestJson, limits.parseBudget());
    if (!parsed.ok()) return failureOf(parsed);
    CompareRequest& request = *parsed.request;
    Image expected;
    std::vector<uint8_t> mask;
    if (request.expectedScene) {
        Scene& scene = *request.expectedScene;
        if (scene.severalImages())
            return invalid({{scene.views.size() > 1 ? "/expected/views" : "/expected/output/buffers",
                             "expected: a comparison scores one colour image, and this scene asks for several (views or output.buffers); "
                             "give one view and buffers [\"color\"]"}});
        if (auto refused = admissionFailure(scene, limits, "/expected")) return *refused;
        std::vector<Problem> problems = importMeshFiles(scene);
        for (Problem& p : problems) p.pointer = "/expected" + p.pointer, p.detail = "expected: " + p.detail;
        if (!problems.empty()) return invalid(std::move(problems));
        if (auto refused = admissionFailure(scene, limits, "/expected")) return *refused;
        RenderResult rendered = renderer.render(scene);
        if (rendered.error) return invalid({{"/expected" + rendered.errorPointer, "expected: " + *rendered.error}}, "The expected scene cannot be rendered");
        expected = std::move(rendered.image);
        if (request.mask) {
            // Object pixels: those a render over a transparent background covers. If the scene's
            // background already is one, the render says; otherwise render it again over one (the
            // scene is ours and done with, so it changes in place rather than being copied).
            if (scene.output.background[3] == 0 && scene.output.channels == 4) {
                mask = maskFromAlpha(expected);
            } else {
                scene.output.background[3] = 0;
                scene.output.channels = 4;
                RenderResult coverage = renderer.render(scene);
                if (coverage.error)
                    return invalid({{"/expected" + coverage.errorPointer, "expected: " + *coverage.error}}, "The expected scene cannot be rendered");
                mask = maskFromAlpha(coverage.image);
            }
        }
    } else {
        auto decoded = decodeUntrustedPng(request.expectedPng, maxSide, maxPixels);
        if (auto* error = std::get_if<std::string>(&decoded)) return invalid({{"/expected", "expected: " + *error}});
        expected = std::move(std::get<Image>(decoded));
        if (request.mask) {
            // Object pixels of a PNG: those its alpha covers (a render over a transparent background).
            // An opaque PNG covers everything and a clear one nothing: neither says which pixels are
            // the objects, so the mask would silently be the whole frame or nothing.
            mask = maskFromAlpha(expected);
            bool opaque = true;
            for (size_t i = 0; i < mask.size() && opaque; ++i) opaque = expected.pixels[i * 4 + 3] == 255;
            if (opaque || std::find(mask.begin(), mask.end(), 1) == mask.end())
                return invalid({{"/mask", std::string("mask: the expected PNG is ") + (opaque ? "opaque (every pixel's alpha is 255" : "clear (every pixel's alpha is 0") +
                                              "), so its alpha cannot say which pixels are the objects'; give the reference scene as expected "
                                              "(its objects are found by rendering it over a transparent background), or a PNG rendered with "
                                              "output.background alpha 0 and channels 4"}});
        }
    }
    auto decoded = decodeUntrustedPng(request.actualPng, maxSide, maxPixels);
    if (auto* error = std::get_if<std::string>(&decoded)) return invalid({{"/actual", "actual: " + *error}});
    Image actual = std::move(std::get<Image>(decoded));
    if (actual.width != expected.width || actual.height != expected.height)
        return invalid({{"/actual", "actual: the image is " + std::to_string(actual.width) + "×" + std::to_string(actual.height) + ", expected is " +
                                        std::to_string(expected.width) + "×" + std::to_string(expected.height)}});

    CompareOptions options;
    options.threshold = request.threshold;
    options.mask = request.mask ? &mask : nullptr;
    options.heatmap = request.heatmap;
    auto asked = [&](CompareMetric m) { return std::find(request.metrics.begin(), request.metrics.end(), m) != request.metrics.end(); };
    options.ssim = asked(CompareMetric::Ssim);
    options.tolerant = asked(CompareMetric::TolerantMeanAbs);
    ImageComparison c = compareImages(expected, actual, options);
    auto optional = [](const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); };
    nlohmann::json answer = {{"width", expected.width}, {"height", expected.height}, {"pixels", c.pixels}};
    for (CompareMetric m : request.metrics) switch (m) {
        case CompareMetric::Rmse:
            answer["rmse"] = optional(c.rmse);
            break;
        case CompareMetric::Psnr:
            answer["psnr"] = optional(c.psnr);
            break;
        case CompareMetric::Ssim:
            answer["ssim"] = optional(c.ssim);
            break;
        case CompareMetric::MaxAbs:
            answer["max_abs"] = c.pixels ? nlohmann::json(c.maxAbs) : nlohmann::json(nullptr);
            break;
        case CompareMetric::MeanAbs:
            answer["mean_abs"] = optional(c.meanAbs);
            break;
        case CompareMetric::TolerantMeanAbs:
            answer["tolerant_mean_abs"] = optional(c.tolerantMeanAbs);
            break;
        case CompareMetric::PixelsOver:
            answer["pixels_over"] = c.pixelsOver;
            break;
        }
    answer["threshold"] = request.threshold;
    if (!request.pass.empty()) {
        // The verdict: every condition on the answer's values. A psnr of null (identical images) is
        // above any min; a value that is null for want of pixels (an empty mask) fails its condition.
        for (const PassCondition& condition : request.pass)
            if (condition.quantity == "pixels_over_fraction")
                answer["pixels_over_fraction"] = c.pixels ? nlohmann::json(double(c.pixelsOver) / double(c.pixels)) : nlohmann::json(nullptr);
        nlohmann::json failed = nlohmann::json::array();
        for (const PassCondition& condition : request.pass) {
            const nlohmann::json& value = answer.at(condition.quantity);
            bool ok = value.is_number() ? (!condition.min || value.get<double>() >= *condition.min) && (!condition.max || value.get<double>() <= *condition.max)
                                        : condition.quantity == "psnr" && c.pixels && !condition.max; // identical: rmse 0
            if (ok) continue;
            nlohmann::json f = {{"quantity", condition.quantity}, {"value", value}};
            if (condition.min) f["min"] = *condition.min;
            if (condition.max) f["max"] = *condition.max;
            failed.push_back(std::move(f));
        }
        answer["verdict"] = {{"pass", failed.empty()}, {"failed", std::move(failed)}};
    }
    if (request.heatmap) answer["heatmap"] = "data:image/png;base64," + base64Encode(encodePng(c.heatmap, PngCompression::Fast));
    JobResult job;
    job.width = expected.width;
    job.height = expected.height;
    job.json = jsonText(answer);
    job.parseMs = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
    return job;
}

} // namespace trompe
