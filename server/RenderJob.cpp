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

namespace {
template <class Parsed> JobResult failure(const Parsed& parsed, const char* invalidTitle) {
    JobResult job;
    job.status = parsed.status;
    job.problems = parsed.problems;
    job.byteOffset = parsed.byteOffset;
    job.title = parsed.status == 400 ? "The body is not valid JSON" : parsed.overBudget ? overBudgetTitle : invalidTitle;
    return job;
}
} // namespace

JobResult failureOf(const ParseResult& parsed) {
    return failure(parsed, "The scene is not valid");
}

JobResult failureOf(const CompareParseResult& parsed) {
    return failure(parsed, "The comparison request is not valid");
}

ParseBudget JobLimits::parseBudget() const {
    ParseBudget budget;
    if (maxSceneMemory > 0) budget.maxValues = maxSceneMemory / bytesPerJsonValue;
    return budget;
}

std::optional<JobResult> admissionFailure(const Scene& scene, const JobLimits& limits, const std::string& pointerPrefix) {
    if (limits.maxSceneMemory == 0) return std::nullopt;
    auto problem = admit(scene, limits.maxSceneMemory);
    if (!problem) return std::nullopt;
    return overBudgetFailure({pointerPrefix + problem->pointer, (pointerPrefix.empty() ? "" : "expected: ") + problem->detail});
}

JobResult overBudgetFailure(Problem problem) {
    JobResult job;
    job.status = 422;
    job.title = overBudgetTitle;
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
    if (auto refused = admissionFailure(*parsed.scene, limits)) {
        refused->parseMs = msSince(start);
        return *refused;
    }
    JobResult job;
    job.sceneHash = hashHex(canonicalSceneJson(*parsed.scene)); // before mesh files become arrays
    // Mesh files are read here, in the worker: a file that crashes a library costs only this job.
    std::vector<Problem> importProblems = importMeshFiles(*parsed.scene);
    job.parseMs = msSince(start);
    if (!importProblems.empty()) {
        job.status = 422;
        job.title = "The scene is not valid";
        job.problems = std::move(importProblems);
        return job;
    }
    // Mesh files count once read: their triangles were unknown before.
    if (auto refused = admissionFailure(*parsed.scene, limits)) {
        refused->parseMs = job.parseMs;
        return *refused;
    }
    RenderResult rendered = renderer.render(*parsed.scene);
    job.stages = rendered.timings;
    if (rendered.error) {
        job.status = rendered.errorStatus;
        job.title = rendered.errorStatus == 503 ? "The service cannot render this scene now" : "The scene cannot be rendered";
        job.problems.push_back({rendered.errorPointer, *rendered.error});
        return job;
    }
    start = Clock::now();
    const PngCompression compression = parsed.scene->output.pngCompression;
    job.width = parsed.scene->output.width;
    job.height = parsed.scene->output.height;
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
        job.status = 500;
        job.title = "PNG encoding failed";
        job.problems.push_back({"", "the PNG encoder failed"});
    }
    return job;
}

} // namespace trompe
