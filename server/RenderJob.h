// One render from request body to PNG bytes: what a worker process runs and `trompe render` runs in-process.
#pragma once

#include "protocol/CompareRequest.h"
#include "renderer/Renderer.h"

#include <string>
#include <string_view>
#include <vector>

namespace trompe {

// One view's PNGs (format 1.1), in the order of output.buffers, and the near and far its depth used.
struct EncodedView {
    std::string name;
    std::optional<double> near, far;
    std::vector<std::pair<Buffer, std::string>> pngs;
};

struct JobResult {
    // Failures: every problem, with pointers; the first gives the answer's status, type and title.
    std::vector<Problem> problems;
    std::optional<size_t> byteOffset;
    std::string png;                // one colour image: its PNG
    std::vector<EncodedView> views; // several images (Scene::severalImages): every view's PNGs; png is then empty
    int width = 0, height = 0;
    double parseMs = 0, encodeMs = 0;
    StageTimings stages;
    std::string json;           // a comparison's answer (POST /v1/compare), instead of a PNG
    std::string referenceCache; // a comparison with a reference scene: "hit" when the worker had its render, else "miss"
    std::string sceneHash;      // renders: the digest of the scene with defaults applied (the ETag's)
    // The worker's render caches (GlRenderer::cacheStats), cumulative, as of this job; for /metrics.
    struct CacheCounters {
        bool present = false;
        uint64_t meshHits = 0, meshMisses = 0, textureHits = 0, textureMisses = 0, evictions = 0;
        uint64_t bytes = 0, budget = 0;
        // The framebuffers and readback buffer kept from frame to frame (gl::TargetStats).
        uint64_t framebufferHits = 0, framebufferAllocations = 0, framebufferBytes = 0, framebufferBudget = 0;
    } renderCache;

    bool ok() const { return problems.empty(); }
    int status() const { return ok() ? 200 : problems.front().status; } // 200, or the failure's (400, 422, 500, 503, 504)
};

// What one job may cost (server/Admission.h): the service's workers have a budget, `trompe render`
// has none unless asked.
struct JobLimits {
    size_t maxSceneMemory = 0; // estimated peak bytes per render; 0: no budget
    ParseBudget parseBudget() const;
};

[[nodiscard]] JobResult runJob(Renderer& renderer, std::string_view sceneJson, const JobLimits& limits = {});

// POST /v1/compare: renders `expected` when it is a scene, decodes the PNGs (the same checks as
// textures), and measures; the answer is JSON in `json`.
[[nodiscard]] JobResult runCompare(Renderer& renderer, std::string_view requestJson, const JobLimits& limits = {});

// A scene's admission as a JobResult: nullopt when it fits the budget (or there is none), else the
// 422. `pointerPrefix` is "/expected" for a comparison's scene.
std::optional<JobResult> admissionFailure(const Scene& scene, const JobLimits& limits, const std::string& pointerPrefix = "");

// The 422 over-budget answer for one problem (overBudgetProblem: a scene's cost or a document's value count).
JobResult overBudgetFailure(Problem problem);

// The failure of a parse as a JobResult, so that the server can answer without a worker when
// validation already fails.
template <class T> JobResult failureOf(const Parsed<T>& parsed) {
    JobResult job;
    job.problems = parsed.problems;
    job.byteOffset = parsed.byteOffset;
    return job;
}

} // namespace trompe
