// POST /v1/compare's body: the reference (a scene or a PNG), the submissions and the scoring options.
#include "CompareRequest.h"

#include "Readers.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <unordered_map>
#include <utility>

namespace trompe {

using namespace parsing;

CompareParseResult parseCompareRequest(std::string_view body, const ParseBudget& budget) {
    CompareParseResult result;
    if (Expected<void, Problem> within = checkParseBudget(body, budget); !within) {
        result.problems.push_back(within.error());
        return result;
    }
    auto parsed = parseJson(body);
    if (auto* syntax = std::get_if<JsonSyntaxError>(&parsed)) {
        ParseResult failure = syntaxFailure(*syntax);
        result.problems = failure.problems;
        result.byteOffset = failure.byteOffset;
        return result;
    }
    const json& doc = std::get<json>(parsed);
    Problems p;
    CompareRequest request;
    ObjectReader r(p, doc, "", {"expected", "actual", "metrics", "heatmap", "legend", "threshold", "mask", "objects", "pass", "object_pass"});
    auto isPngUri = [](const json& v) { return v.is_string() && v.get_ref<const std::string&>().rfind("data:image/png;base64,", 0) == 0; };
    auto notPngUri = [&](const std::string& pointer) {
        p.add(pointer, place(pointer) + " must be a data:image/png;base64, URI (no paths or URLs are fetched)");
    };
    auto pngUri = [&](const char* key, std::string& out) {
        if (!r.string(key, out)) return;
        if (!isPngUri(r.get(key))) notPngUri(r.at(key));
    };
    std::vector<Problem> sceneProblems;
    if (r.require("expected")) {
        const json& expected = r.get("expected");
        if (expected.is_object()) {
            // A scene: its problems, in its own document order, under /expected.
            ParseResult scene = parseSceneDocument(expected);
            for (Problem& problem : scene.problems) sceneProblems.push_back({"/expected" + problem.pointer, "expected: " + problem.detail});
            request.expectedScene = std::move(scene.value);
        } else if (expected.is_string()) {
            pngUri("expected", request.expectedPng);
        } else {
            p.add("/expected", "expected must be a PNG data URI or a scene, not " + std::string(typeName(expected)));
        }
    }
    if (r.require("actual")) {
        // One PNG, or a class of them: [PNG or {"id": "alice", "png": PNG}, ...], ids unique.
        const json& actual = r.get("actual");
        if (actual.is_array()) {
            request.several = true;
            if (actual.empty() || actual.size() > maxSubmissions)
                p.add("/actual", "actual must hold 1.." + std::to_string(maxSubmissions) + " submissions, not " + std::to_string(actual.size()));
            for (size_t i = 0; i < actual.size() && i < maxSubmissions; ++i) {
                std::string at = join("/actual", i);
                Submission s{std::to_string(i), "", at};
                if (actual[i].is_object()) {
                    ObjectReader entry(p, actual[i], at, {"id", "png"});
                    if (entry.string("id", s.id) && (s.id.empty() || s.id.size() > 128))
                        p.add(entry.at("id"), place(entry.at("id")) + " must be 1..128 characters");
                    s.pointer = entry.at("png");
                    if (entry.require("png")) {
                        if (!isPngUri(entry.get("png")))
                            notPngUri(s.pointer);
                        else
                            s.png = entry.get("png").get<std::string>();
                    }
                } else if (isPngUri(actual[i])) {
                    s.png = actual[i].get<std::string>();
                } else {
                    p.add(at, place(at) + " must be a data:image/png;base64, URI or {\"id\", \"png\"}, not " + std::string(typeName(actual[i])));
                }
                bool duplicate = std::any_of(request.submissions.begin(), request.submissions.end(), [&](const Submission& o) { return o.id == s.id; });
                if (duplicate) p.add(actual[i].is_object() ? join(at, "id") : at, place(at) + ": the id \"" + s.id + "\" is taken by an earlier submission");
                request.submissions.push_back(std::move(s));
            }
        } else if (isPngUri(actual)) {
            request.submissions.push_back({"0", actual.get<std::string>(), "/actual"});
        } else {
            p.add("/actual", "actual must be a data:image/png;base64, URI or an array of submissions, not " +
                                 std::string(actual.is_string() ? "another string (no paths or URLs are fetched)" : typeName(actual)));
        }
    }
    // The metrics by name, and the quantities a pass condition may name: them and pixels_over_fraction.
    static const std::pair<const char*, CompareMetric> names[] = {{"rmse", CompareMetric::Rmse},
                                                                  {"psnr", CompareMetric::Psnr},
                                                                  {"ssim", CompareMetric::Ssim},
                                                                  {"max_abs", CompareMetric::MaxAbs},
                                                                  {"mean_abs", CompareMetric::MeanAbs},
                                                                  {"tolerant_mean_abs", CompareMetric::TolerantMeanAbs},
                                                                  {"pixels_over", CompareMetric::PixelsOver},
                                                                  {"pixels_over_fraction", CompareMetric::PixelsOver}};
    const auto metricNames = std::begin(names), metricNamesEnd = std::end(names) - 1;
    if (r.has("metrics")) {
        const json& metrics = r.get("metrics");
        if (!metrics.is_array() || metrics.empty()) {
            p.add("/metrics", "metrics must be a non-empty array of metric names");
        } else {
            request.metrics.clear();
            for (size_t i = 0; i < metrics.size(); ++i) {
                auto it = std::find_if(metricNames, metricNamesEnd, [&](const auto& n) { return metrics[i].is_string() && metrics[i] == n.first; });
                if (it == metricNamesEnd)
                    p.add(join("/metrics", i),
                          "metrics/" + std::to_string(i) + " must be one of rmse, psnr, ssim, max_abs, mean_abs, tolerant_mean_abs, pixels_over");
                else if (std::find(request.metrics.begin(), request.metrics.end(), it->second) == request.metrics.end())
                    request.metrics.push_back(it->second);
            }
        }
    }
    r.boolean("heatmap", request.heatmap);
    r.boolean("legend", request.legend);
    r.number("threshold", request.threshold, 0, 1);
    const Scene* scene = request.expectedScene ? &*request.expectedScene : nullptr;
    bool expectedPng = r.has("expected") && r.get("expected").is_string();
    if (r.has("mask")) {
        // true (object pixels), a mask PNG, or {"objects": [index or name, ...]}.
        const json& mask = r.get("mask");
        if (mask.is_boolean()) {
            request.mask = mask.get<bool>() ? MaskKind::Coverage : MaskKind::None;
        } else if (isPngUri(mask)) {
            request.mask = MaskKind::Png;
            request.maskPng = mask.get<std::string>();
        } else if (mask.is_object()) {
            ObjectReader objects(p, mask, "/mask", {"objects"});
            if (objects.require("objects")) {
                const json& list = objects.get("objects");
                request.mask = MaskKind::Objects;
                if (expectedPng)
                    p.add("/mask/objects", "mask/objects needs the reference scene as expected (its object pass says which pixels are whose); a PNG cannot");
                else if (!list.is_array() || list.empty())
                    p.add("/mask/objects", "mask/objects must be a non-empty array of object indices or names");
                else if (scene)
                    for (size_t i = 0; i < list.size(); ++i) {
                        std::string at = join("/mask/objects", i);
                        std::optional<uint32_t> found;
                        if (list[i].is_number_unsigned() && list[i].get<uint64_t>() < scene->objects.size()) found = uint32_t(list[i].get<uint64_t>());
                        for (size_t k = 0; list[i].is_string() && k < scene->objects.size() && !found; ++k)
                            if (scene->objects[k].name == list[i].get<std::string>()) found = uint32_t(k);
                        if (!found)
                            p.add(at, place(at) + " must be an index below " + std::to_string(scene->objects.size()) +
                                          " or the name of one of expected's objects, not " + list[i].dump());
                        else
                            request.maskObjects.push_back(*found);
                    }
                std::sort(request.maskObjects.begin(), request.maskObjects.end());
                request.maskObjects.erase(std::unique(request.maskObjects.begin(), request.maskObjects.end()), request.maskObjects.end());
            }
        } else {
            p.add("/mask", "mask must be true or false, a data:image/png;base64, URI (white: compared) or {\"objects\": [...]}, not " +
                               std::string(mask.is_string() ? "another string" : typeName(mask)));
        }
    }
    if (r.boolean("objects", request.perObject) && request.perObject && expectedPng)
        p.add("/objects", "objects: scores per object need the reference scene as expected (its object pass says which pixels are whose); a PNG cannot");
    // {"psnr": {"min": 35}, "pixels_over_fraction": {"max": 0.01}}: every condition must hold, of the
    // scored pixels ("pass") or of each object's ("object_pass").
    auto readPass = [&](const char* key, std::vector<PassCondition>& out) {
        if (!r.has(key)) return;
        const std::string at = join("", key);
        ObjectReader pass(p, r.get(key), at, {"rmse", "psnr", "ssim", "max_abs", "mean_abs", "tolerant_mean_abs", "pixels_over", "pixels_over_fraction"});
        if (pass.ok() && r.get(key).empty()) p.add(at, std::string(key) + " must name at least one condition, e.g. {\"psnr\": {\"min\": 35}}");
        for (const auto& [name, metric] : names) {
            if (!pass.has(name)) continue;
            ObjectReader bounds(p, pass.get(name), pass.at(name), {"min", "max"});
            if (!bounds.ok()) continue;
            PassCondition condition{name, {}, {}};
            double v = 0;
            if (bounds.number("min", v, -1e300, 1e300)) condition.min = v;
            if (bounds.number("max", v, -1e300, 1e300)) condition.max = v;
            if (!condition.min && !condition.max) {
                if (!bounds.has("min") && !bounds.has("max")) p.add(pass.at(name), std::string(key) + "/" + name + " needs a min or a max");
                continue; // else its bad bound is reported already
            }
            if (condition.min && condition.max && *condition.min > *condition.max) {
                p.add(join(pass.at(name), "max"), std::string(key) + "/" + name + "/max is below its min: no value could pass");
                continue;
            }
            if (std::find(request.metrics.begin(), request.metrics.end(), metric) == request.metrics.end()) request.metrics.push_back(metric);
            out.push_back(std::move(condition));
        }
    };
    readPass("pass", request.pass);
    readPass("object_pass", request.objectPass);
    if (!request.objectPass.empty()) {
        if (expectedPng)
            p.add("/object_pass",
                  "object_pass: conditions per object need the reference scene as expected (its object pass says which pixels are whose); a PNG cannot");
        request.perObject = true; // the scores they are checked on
    }
    std::vector<Problem> all = std::move(p.list());
    all.insert(all.end(), sceneProblems.begin(), sceneProblems.end());
    if (!all.empty()) {
        result.problems = inDocumentOrder(doc, std::move(all));
        for (Problem& problem : result.problems) problem.title = "The comparison request is not valid";
        return result;
    }
    result.value = std::move(request);
    return result;
}

} // namespace trompe
