#include "RenderJob.h"

#include "Admission.h"

#include "assets/MeshImport.h"
#include "assets/PngCodec.h"
#include "protocol/CanonicalScene.h"
#include "protocol/Hash.h"
#include "protocol/JsonScan.h"

#include <chrono>

namespace trompe {

namespace {
using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point start) {
    return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}
} // namespace

ParseBudget JobLimits::parseBudget() const {
    ParseBudget budget;
    if (maxSceneMemory > 0) budget.maxValues = maxSceneMemory / bytesPerJsonValue;
    return budget;
}

std::optional<JobResult> admissionFailure(const Scene& scene, const JobLimits& limits, const std::string& pointerPrefix) {
    if (limits.maxSceneMemory == 0) return std::nullopt;
    auto problem = admit(scene, limits.maxSceneMemory);
    if (!problem) return std::nullopt;
    problem->pointer = pointerPrefix + problem->pointer;
    problem->detail = (pointerPrefix.empty() ? "" : "expected: ") + problem->detail;
    return overBudgetFailure(std::move(*problem));
}

JobResult overBudgetFailure(Problem problem) {
    JobResult job;
    job.problems.push_back(std::move(problem));
    return job;
}

JobResult runJob(Renderer& renderer, std::string_view sceneJson, const JobLimits& limits) {
    auto start = Clock::now();
    ParseResult parsed = parseScene(sceneJson, limits.parseBudget());
    double parseMs = msSince(start);
    if (!parsed.ok()) {
        JobResult job = failureOf(parsed);
        job.parseMs = parseMs;
        return job;
    }
    if (auto refused = admissionFailure(*parsed.value, limits)) {
        refused->parseMs = msSince(start);
        return *refused;
    }
    JobResult job;
    job.sceneHash = hashHex(canonicalSceneJson(*parsed.value)); // before mesh files become arrays
    // Mesh files are read here, in the worker: a file that crashes a library costs only this job.
    std::vector<Problem> importProblems = importMeshFiles(*parsed.value);
    job.parseMs = msSince(start);
    if (!importProblems.empty()) {
        job.problems = std::move(importProblems);
        return job;
    }
    // Mesh files count once read: their triangles were unknown before.
    if (auto refused = admissionFailure(*parsed.value, limits)) {
        refused->parseMs = job.parseMs;
        return *refused;
    }
    RenderResult rendered = renderer.render(*parsed.value);
    job.stages = rendered.timings;
    if (rendered.problem) {
        Problem& problem = job.problems.emplace_back(std::move(*rendered.problem));
        problem.title = problem.status == 503 ? "The service cannot render this scene now" : "The scene cannot be rendered";
        return job;
    }
    start = Clock::now();
    const PngCompression compression = parsed.value->output.pngCompression;
    job.width = parsed.value->output.width;
    job.height = parsed.value->output.height;
    bool encoded = true;
    if (rendered.views.empty()) {
        job.png = encodePng(rendered.image, compression);
        encoded = !job.png.empty();
        renderer.recycle(std::move(rendered.image)); // the next render's readback buffer
    }
    for (const RenderedView& view : rendered.views) {
        EncodedView out{view.name, view.near, view.far, {}};
        for (const RenderedImage& image : view.images) {
            out.pngs.emplace_back(image.buffer, encodePng(image.image, compression));
            encoded &= !out.pngs.back().second.empty();
        }
        job.views.push_back(std::move(out));
    }
    job.encodeMs = msSince(start);
    if (!encoded) {
        job.problems.push_back({.pointer = "", .detail = "the PNG encoder failed", .status = 500, .type = "render-failed", .title = "PNG encoding failed"});
    }
    return job;
}

} // namespace trompe
