// POST /v1/compare in a worker: what a grader runs to score students' images against a reference.
#include "RenderJob.h"

#include "assets/Base64.h"
#include "assets/MeshImport.h"
#include "assets/PngCodec.h"
#include "assets/TextureImage.h"
#include "protocol/CanonicalScene.h"
#include "protocol/JsonText.h"
#include "renderer/ImageMetrics.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <list>
#include <memory>
#include <mutex>

namespace trompe {

namespace {

using Clock = std::chrono::steady_clock;
using nlohmann::json;

JobResult invalid(std::vector<Problem> problems, const char* title = "The comparison request is not valid") {
    for (Problem& problem : problems) problem.status = 422, problem.type = "invalid-scene", problem.title = title;
    JobResult job;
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
constexpr int maxSide = Limits::maxImageSide;
constexpr size_t maxPixels = Limits::maxImagePixels;

// What a reference scene gives a comparison: its colour image and, when asked for once, its
// coverage (alpha > 0 over a transparent background) and its single-sample object ids (0 for the
// background, k + 1 for objects[k]).
struct Reference {
    Image color;
    std::optional<std::vector<uint8_t>> coverage;
    std::optional<std::vector<uint16_t>> ids;
    size_t bytes() const { return color.pixels.size() + (coverage ? coverage->size() : 0) + (ids ? ids->size() * 2 : 0); }
};

// Reference renders kept by this process across requests, by canonical scene (compared in full),
// least recently used out first: a class graded in several requests renders its reference once
// per worker. The worker answers one job at a time; the mutex is for `trompe compare` and tests.
class ReferenceCache {
public:
    static constexpr size_t budget = 64u << 20;

    std::shared_ptr<const Reference> find(const std::string& key) {
        std::lock_guard lock(mutex_);
        for (auto it = entries_.begin(); it != entries_.end(); ++it)
            if (it->first == key) {
                entries_.splice(entries_.begin(), entries_, it);
                return it->second;
            }
        return nullptr;
    }
    void insert(const std::string& key, std::shared_ptr<const Reference> reference) {
        std::lock_guard lock(mutex_);
        for (auto it = entries_.begin(); it != entries_.end(); ++it)
            if (it->first == key) {
                bytes_ -= costOf(*it);
                entries_.erase(it);
                break;
            }
        if (reference->bytes() + key.size() > budget) return;
        entries_.emplace_front(key, std::move(reference));
        bytes_ += costOf(entries_.front());
        while (bytes_ > budget) bytes_ -= costOf(entries_.back()), entries_.pop_back();
    }

private:
    using Entry = std::pair<std::string, std::shared_ptr<const Reference>>;
    static size_t costOf(const Entry& e) { return e.first.size() + e.second->bytes(); }
    std::mutex mutex_;
    size_t bytes_ = 0;
    std::list<Entry> entries_;
};

ReferenceCache& referenceCache() {
    static ReferenceCache cache;
    return cache;
}

// The reference scene's images this request needs, from the cache or rendered (then kept).
std::variant<std::shared_ptr<const Reference>, JobResult> referenceOf(Renderer& renderer, Scene& scene, bool needCoverage, bool needIds,
                                                                      const JobLimits& limits, bool& hit) {
    // Scored at 8 bits: the actual image is decoded to 8 (16-bit PNGs round(v/257)), and a 16-bit
    // reference (format 1.2's bit_depth) rounds to the same levels ± 1.
    scene.output.bitDepth = 8;
    std::string key = canonicalSceneJson(scene);
    auto cached = referenceCache().find(key);
    if (cached && (!needCoverage || cached->coverage) && (!needIds || cached->ids)) {
        hit = true;
        return cached;
    }
    hit = false;
    needCoverage = needCoverage || (cached && cached->coverage);
    needIds = needIds || (cached && cached->ids);
    if (needIds && scene.objects.size() > 65534)
        return invalid(
            {{"/expected/objects", "expected: scores or masks by object need the object pass, which tells at most 65,534 objects apart; this scene has " +
                                       std::to_string(scene.objects.size())}});
    if (auto refused = admissionFailure(scene, limits, "/expected")) return *refused;
    std::vector<Problem> problems = importMeshFiles(scene);
    for (Problem& p : problems) p.pointer = "/expected" + p.pointer, p.detail = "expected: " + p.detail;
    if (!problems.empty()) return invalid(std::move(problems));
    if (auto refused = admissionFailure(scene, limits, "/expected")) return *refused;
    auto failed = [](const RenderResult& r) {
        return invalid({{"/expected" + r.problem->pointer, "expected: " + r.problem->detail}}, "The expected scene cannot be rendered");
    };
    auto reference = std::make_shared<Reference>();
    if (needIds) scene.output.buffers = {Buffer::Color, Buffer::ObjectId};
    RenderResult rendered = renderer.render(scene);
    if (rendered.problem) return failed(rendered);
    if (needIds) {
        reference->color = std::move(rendered.views.at(0).images.at(0).image);
        const Image& idImage = rendered.views[0].images.at(1).image;
        reference->ids.emplace(size_t(idImage.width) * idImage.height);
        for (int y = 0; y < idImage.height; ++y)
            for (int x = 0; x < idImage.width; ++x) (*reference->ids)[size_t(y) * idImage.width + x] = idImage.sample16(x, y, 0);
        scene.output.buffers = {Buffer::Color};
    } else {
        reference->color = std::move(rendered.image);
    }
    if (needCoverage) {
        // Object pixels: those a render over a transparent background covers. If the scene's
        // background already is one, the render says; otherwise render it again over one (the
        // scene is ours and done with, so it changes in place rather than being copied).
        if (scene.output.background[3] == 0 && scene.output.channels == 4) {
            reference->coverage = maskFromAlpha(reference->color);
        } else {
            scene.output.background[3] = 0;
            scene.output.channels = 4;
            RenderResult coverage = renderer.render(scene);
            if (coverage.problem) return failed(coverage);
            reference->coverage = maskFromAlpha(coverage.image);
        }
    }
    referenceCache().insert(key, reference);
    return std::shared_ptr<const Reference>(std::move(reference));
}

// A rectangle of an image (8-bit, any channels), or of a per-pixel mask.
Image crop(const Image& image, int x0, int y0, int w, int h) {
    Image out{w, h, image.channels, std::vector<uint8_t>(size_t(w) * h * image.pixelBytes()), image.bitDepth};
    for (int y = 0; y < h; ++y) std::copy_n(image.at(x0, y0 + y), size_t(w) * image.pixelBytes(), out.pixels.data() + size_t(y) * w * image.pixelBytes());
    return out;
}

json optional(const std::optional<double>& v) {
    return v ? json(*v) : json(nullptr);
}

// The asked metrics of a comparison, as the answer names them.
void writeMetrics(json& out, const ImageComparison& c, const std::vector<CompareMetric>& metrics) {
    out["pixels"] = c.pixels;
    for (CompareMetric m : metrics) switch (m) {
        case CompareMetric::Rmse:
            out["rmse"] = optional(c.rmse);
            break;
        case CompareMetric::Psnr:
            out["psnr"] = optional(c.psnr);
            break;
        case CompareMetric::Ssim:
            out["ssim"] = optional(c.ssim);
            break;
        case CompareMetric::MaxAbs:
            out["max_abs"] = c.pixels ? json(c.maxAbs) : json(nullptr);
            break;
        case CompareMetric::MeanAbs:
            out["mean_abs"] = optional(c.meanAbs);
            break;
        case CompareMetric::TolerantMeanAbs:
            out["tolerant_mean_abs"] = optional(c.tolerantMeanAbs);
            break;
        case CompareMetric::PixelsOver:
            out["pixels_over"] = c.pixelsOver;
            break;
        }
}

// The conditions that `entry` (an image's or an object's scores) fails, each with the value it met.
// A psnr of null (identical images) is above any min; a value that is null for want of pixels (an
// empty mask) fails its condition.
json failedConditions(json& entry, const std::vector<PassCondition>& pass) {
    size_t pixels = entry.at("pixels").get<size_t>();
    for (const PassCondition& condition : pass)
        if (condition.quantity == "pixels_over_fraction")
            entry["pixels_over_fraction"] = pixels ? json(entry.at("pixels_over").get<double>() / double(pixels)) : json(nullptr);
    json failed = json::array();
    for (const PassCondition& condition : pass) {
        const json& value = entry.at(condition.quantity);
        bool ok = value.is_number() ? (!condition.min || value.get<double>() >= *condition.min) && (!condition.max || value.get<double>() <= *condition.max)
                                    : condition.quantity == "psnr" && pixels && !condition.max; // identical: rmse 0
        if (ok) continue;
        json f = {{"quantity", condition.quantity}, {"value", value}};
        if (condition.min) f["min"] = *condition.min;
        if (condition.max) f["max"] = *condition.max;
        failed.push_back(std::move(f));
    }
    return failed;
}

// The verdict: `pass` on the scored pixels, and `object_pass` on each object's scores (a failure
// there names its object).
json verdictOf(json& entry, const CompareRequest& request) {
    json failed = failedConditions(entry, request.pass);
    if (!request.objectPass.empty())
        for (auto& [key, object] : entry.at("objects").items())
            for (json& f : failedConditions(object, request.objectPass)) {
                f["object"] = key;
                failed.push_back(std::move(f));
            }
    bool passed = failed.empty();
    return {{"pass", passed}, {"failed", std::move(failed)}};
}

// Scores per object of the reference: each object's pixels by the object pass, compared on the
// smallest rectangle that holds them and every pixel their metrics read (SSIM windows reach 5
// pixels, the tolerant metric 1), so each equals a whole-frame comparison masked to that object.
json perObjectScores(const Image& expected, const Image& actual, const std::vector<uint16_t>& ids, const Scene& scene, const CompareOptions& base,
                     const std::vector<CompareMetric>& metrics) {
    const int width = expected.width, height = expected.height;
    struct Box {
        int x0 = INT32_MAX, y0 = INT32_MAX, x1 = -1, y1 = -1;
    };
    std::vector<Box> boxes(scene.objects.size() + 1);
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            uint16_t id = ids[size_t(y) * width + x];
            if (id == 0 || id > scene.objects.size()) continue;
            Box& b = boxes[id];
            b.x0 = std::min(b.x0, x), b.y0 = std::min(b.y0, y), b.x1 = std::max(b.x1, x), b.y1 = std::max(b.y1, y);
        }
    json out = json::object();
    constexpr int reach = 5;
    for (size_t k = 0; k < scene.objects.size(); ++k) {
        const Box& b = boxes[k + 1];
        if (b.x1 < 0) continue; // not seen in the reference: nothing of it to score
        int x0 = std::max(0, b.x0 - reach), y0 = std::max(0, b.y0 - reach);
        int w = std::min(width - 1, b.x1 + reach) - x0 + 1, h = std::min(height - 1, b.y1 + reach) - y0 + 1;
        std::vector<uint8_t> mask(size_t(w) * h);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) mask[size_t(y) * w + x] = ids[size_t(y0 + y) * width + x0 + x] == k + 1;
        CompareOptions options = base;
        options.mask = &mask;
        options.heatmap = false;
        ImageComparison c = compareImages(crop(expected, x0, y0, w, h), crop(actual, x0, y0, w, h), options);
        json entry = {{"index", k}};
        if (scene.objects[k].name) entry["name"] = *scene.objects[k].name;
        writeMetrics(entry, c, metrics);
        out[scene.objects[k].name.value_or(std::to_string(k))] = std::move(entry);
    }
    return out;
}

// The heatmap's legend: its colours over 0..36 levels of difference, 8 pixels a level, with a tick and
// a label every 8 levels, drawn in a 3×5 pixel font at twice its size.
Image legendImage() {
    constexpr int cell = 8, levels = 36, rampHeight = 14, margin = 6, width = cell * levels + 2 * margin, height = rampHeight + 18;
    Image out{width, height, 3, std::vector<uint8_t>(size_t(width) * height * 3, 255), 8};
    auto set = [&](int x, int y, std::array<uint8_t, 3> rgb) {
        if (x >= 0 && x < width && y >= 0 && y < height) std::copy(rgb.begin(), rgb.end(), out.pixels.begin() + (size_t(y) * width + x) * 3);
    };
    for (int x = 0; x < cell * levels; ++x)
        for (int y = 0; y < rampHeight; ++y) set(x + margin, y, heatmapColor(x / cell)); // the heatmap's own colours, a level per cell
    static const char* digits[10] = {"111101101101111", "010110010010111", "111001111100111", "111001111001111", "101101111001001",
                                     "111100111001111", "111100111101111", "111001001010010", "111101111101111", "111101111001111"};
    for (int level = 0; level <= 32; level += 8) {
        int x = margin + level * cell;
        for (int y = rampHeight; y < rampHeight + 3; ++y) set(x, y, {0, 0, 0});
        std::string label = std::to_string(level);
        int left = x - int(label.size()) * 4 + 1;
        for (size_t i = 0; i < label.size(); ++i)
            for (int gy = 0; gy < 5; ++gy)
                for (int gx = 0; gx < 3; ++gx)
                    if (digits[label[i] - '0'][gy * 3 + gx] == '1')
                        for (int s = 0; s < 4; ++s) set(left + int(i) * 8 + gx * 2 + s % 2, rampHeight + 5 + gy * 2 + s / 2, {0, 0, 0});
    }
    return out;
}

json legendJson() {
    return {{"png", "data:image/png;base64," + base64Encode(encodePng(legendImage(), PngCompression::Fast))},
            {"scale", 8},
            {"difference", "the largest of a pixel's three channel differences d, in levels 0..255"},
            {"red", "min(255, 16·d)"},
            {"green", "clamp(16·d − 255, 0, 255)"},
            {"blue", 0},
            {"stops", json::array({{{"difference", 0}, {"rgb", {0, 0, 0}}},
                                   {{"difference", 255.0 / 16}, {"rgb", {255, 0, 0}}},
                                   {{"difference", 255.0 / 8}, {"rgb", {255, 255, 0}}}})},
            {"outside_mask", {0, 0, 64}}};
}

} // namespace

JobResult runCompare(Renderer& renderer, std::string_view requestJson, const JobLimits& limits) {
    auto start = Clock::now();
    CompareParseResult parsed = parseCompareRequest(requestJson, limits.parseBudget());
    if (!parsed.ok()) return failureOf(parsed);
    CompareRequest& request = *parsed.value;
    // The reference image: the cached render itself (not a copy of it), or the decoded PNG.
    const Image* expectedImage = nullptr;
    Image decodedPng;
    std::vector<uint8_t> mask;
    std::shared_ptr<const Reference> reference;
    JobResult job;
    if (request.expectedScene) {
        Scene& scene = *request.expectedScene;
        if (scene.severalImages())
            return invalid({{scene.views.size() > 1 ? "/expected/views" : "/expected/output/buffers",
                             "expected: a comparison scores one colour image, and this scene asks for several (views or output.buffers); "
                             "give one view and buffers [\"color\"]"}});
        bool hit = false;
        auto found = referenceOf(renderer, scene, request.mask == MaskKind::Coverage, request.perObject || request.mask == MaskKind::Objects, limits, hit);
        if (auto* failure = std::get_if<JobResult>(&found)) return std::move(*failure);
        reference = std::get<std::shared_ptr<const Reference>>(found);
        job.referenceCache = hit ? "hit" : "miss";
        expectedImage = &reference->color;
        if (request.mask == MaskKind::Coverage) mask = *reference->coverage;
        if (request.mask == MaskKind::Objects) {
            mask.resize(reference->ids->size());
            for (size_t i = 0; i < mask.size(); ++i) {
                uint16_t id = (*reference->ids)[i];
                mask[i] = id > 0 && std::binary_search(request.maskObjects.begin(), request.maskObjects.end(), uint32_t(id - 1));
            }
        }
    } else {
        auto decoded = decodeUntrustedPng(request.expectedPng, maxSide, maxPixels);
        if (!decoded) return invalid({{"/expected", "expected: " + decoded.error()}});
        decodedPng = std::move(decoded).value();
        expectedImage = &decodedPng;
        if (request.mask == MaskKind::Coverage) {
            // Object pixels of a PNG: those its alpha covers (a render over a transparent background).
            // An opaque PNG covers everything and a clear one nothing: neither says which pixels are
            // the objects, so the mask would silently be the whole frame or nothing.
            mask = maskFromAlpha(decodedPng);
            bool opaque = true;
            for (size_t i = 0; i < mask.size() && opaque; ++i) opaque = decodedPng.pixels[i * 4 + 3] == 255;
            if (opaque || std::find(mask.begin(), mask.end(), 1) == mask.end())
                return invalid(
                    {{"/mask", std::string("mask: the expected PNG is ") + (opaque ? "opaque (every pixel's alpha is 255" : "clear (every pixel's alpha is 0") +
                                   "), so its alpha cannot say which pixels are the objects'; give the reference scene as expected "
                                   "(its objects are found by rendering it over a transparent background), a mask PNG, or a PNG "
                                   "rendered with output.background alpha 0 and channels 4"}});
        }
    }
    const Image& expected = *expectedImage;
    // Another image of the wrong size: the one problem both the mask and a submission can have.
    auto sizeMismatch = [&](const char* what, const Image& image) {
        return std::string(what) + ": the image is " + std::to_string(image.width) + "×" + std::to_string(image.height) + ", expected is " +
               std::to_string(expected.width) + "×" + std::to_string(expected.height);
    };
    if (request.mask == MaskKind::Png) {
        // White (red ≥ 128 where alpha ≥ 128) is compared, black or clear is not.
        auto decoded = decodeUntrustedPng(request.maskPng, maxSide, maxPixels);
        if (!decoded) return invalid({{"/mask", "mask: " + decoded.error()}});
        const Image& m = *decoded;
        if (m.width != expected.width || m.height != expected.height) return invalid({{"/mask", sizeMismatch("mask", m)}});
        mask.resize(size_t(m.width) * m.height);
        for (size_t i = 0; i < mask.size(); ++i) mask[i] = m.pixels[i * 4] >= 128 && m.pixels[i * 4 + 3] >= 128;
    }

    CompareOptions options;
    options.threshold = request.threshold;
    options.mask = request.mask != MaskKind::None ? &mask : nullptr;
    options.heatmap = request.heatmap;
    auto asked = [&](CompareMetric m) { return std::find(request.metrics.begin(), request.metrics.end(), m) != request.metrics.end(); };
    options.ssim = asked(CompareMetric::Ssim);
    options.tolerant = asked(CompareMetric::TolerantMeanAbs);

    // Each submission: its metrics, verdict, per-object scores and heatmap. In an array, one that
    // cannot be read is an error of its own and the others are still scored.
    json answer = {{"width", expected.width}, {"height", expected.height}, {"threshold", request.threshold}};
    json submissions = json::array();
    size_t passed = 0, failed = 0, errors = 0;
    const bool verdicts = !request.pass.empty() || !request.objectPass.empty();
    for (const Submission& submission : request.submissions) {
        json entry;
        std::optional<Problem> problem;
        auto decoded = decodeUntrustedPng(submission.png, maxSide, maxPixels);
        if (!decoded) {
            problem = Problem{submission.pointer, "actual: " + decoded.error()};
        } else if (const Image& actual = *decoded; actual.width != expected.width || actual.height != expected.height) {
            problem = Problem{submission.pointer, sizeMismatch("actual", actual)};
        } else {
            ImageComparison c = compareImages(expected, actual, options);
            writeMetrics(entry, c, request.metrics);
            if (request.perObject) entry["objects"] = perObjectScores(expected, actual, *reference->ids, *request.expectedScene, options, request.metrics);
            if (verdicts) {
                entry["verdict"] = verdictOf(entry, request);
                ++(entry["verdict"]["pass"].get<bool>() ? passed : failed);
            }
            if (request.heatmap) entry["heatmap"] = "data:image/png;base64," + base64Encode(encodePng(c.heatmap, PngCompression::Fast));
        }
        if (problem && !request.several) return invalid({*problem});
        if (!request.several) {
            answer.update(entry);
            break;
        }
        if (problem) {
            ++errors;
            entry["error"] = {{"pointer", problem->pointer}, {"detail", problem->detail}};
            if (verdicts) entry["verdict"] = {{"pass", false}, {"failed", json::array()}};
        }
        entry["id"] = submission.id;
        submissions.push_back(std::move(entry));
    }
    if (request.several) {
        answer["submissions"] = std::move(submissions);
        answer["summary"] = {{"submissions", request.submissions.size()}, {"errors", errors}};
        if (verdicts) answer["summary"]["passed"] = passed, answer["summary"]["failed"] = failed + errors;
    }
    if (request.legend) answer["legend"] = legendJson();
    job.width = expected.width;
    job.height = expected.height;
    job.json = jsonText(answer);
    job.parseMs = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
    return job;
}

} // namespace trompe
