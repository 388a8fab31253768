// The in-process commands: render, validate, compare and --version (app/Commands.h).
#include "Commands.h"

#include "assets/Base64.h"
#include "assets/MeshImport.h"
#include "protocol/JsonText.h"
#include "protocol/SceneParser.h"
#include "renderer/GlRenderer.h"
#include "server/RenderJob.h"
#include "server/Router.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <malloc.h>
#include <unistd.h>

namespace trompe::app {

namespace {

bool readInput(const std::string& path, std::string& out) {
    if (path == "-") {
        std::ostringstream s;
        s << std::cin.rdbuf();
        out = s.str();
        return true;
    }
    std::ifstream in(path, std::ios::binary);
    if (!in) return false;
    std::ostringstream s;
    s << in.rdbuf();
    out = s.str();
    return true;
}

void printProblems(const JobResult& job, const std::string& prefix = "") {
    std::fprintf(stderr, "%s%d %s\n", prefix.c_str(), job.status(), job.problems.front().title.c_str());
    for (const Problem& p : job.problems)
        std::fprintf(stderr, "%s  %s: %s\n", prefix.c_str(), p.pointer.empty() ? "(document)" : p.pointer.c_str(), p.detail.c_str());
}

std::string pngDataUri(const std::string& bytes) {
    return "data:image/png;base64," + base64Encode(bytes);
}

bool writeFile(const std::string& path, const std::string& bytes) {
    std::ofstream out(path, std::ios::binary);
    out.write(bytes.data(), std::streamsize(bytes.size()));
    return bool(out);
}

// "[12/200] examples/x.json" on one line of a terminal, redrawn; nothing when stderr is not one.
class Progress {
public:
    explicit Progress(size_t total) : total_(total), shown_(total > 1 && isatty(STDERR_FILENO)) {}
    void at(size_t k, const std::string& name) {
        if (shown_) std::fprintf(stderr, "\r\033[K[%zu/%zu] %s", k + 1, total_, name.c_str());
    }
    void clear() {
        if (shown_) std::fprintf(stderr, "\r\033[K");
    }

private:
    size_t total_;
    bool shown_;
};

} // namespace

int render(const RenderArgs& args) {
    std::vector<std::string> scenePaths = args.scenes;
    const std::string& outPath = args.output;
    long shardIndex = -1, shardCount = 0;
    if (!args.shard.empty()) {
        const std::string& spec = args.shard;
        std::string index = spec.find('/') == std::string::npos ? "" : spec.substr(0, spec.find('/'));
        std::string count = spec.substr(spec.find('/') == std::string::npos ? 0 : spec.find('/') + 1);
        if (index.empty() && spec.find('/') == std::string::npos && std::getenv("JOB_COMPLETION_INDEX")) index = std::getenv("JOB_COMPLETION_INDEX");
        char* end = nullptr;
        shardCount = std::strtol(count.c_str(), &end, 10);
        bool countOk = !count.empty() && *end == 0 && shardCount >= 1 && shardCount <= 100000;
        shardIndex = index.empty() ? -1 : std::strtol(index.c_str(), &end, 10);
        if (!countOk || index.empty() || *end != 0 || shardIndex < 0 || shardIndex >= shardCount)
            return std::fprintf(stderr, "render: --shard takes INDEX/COUNT with 0 <= INDEX < COUNT (or COUNT with JOB_COMPLETION_INDEX set), not \"%s\"\n",
                                spec.c_str()),
                   usage;
    }
    // Where each scene goes: OUT itself for one scene, DIR/<stem>.png for several (names must differ).
    bool many = scenePaths.size() > 1 || shardCount > 0;
    size_t listed = scenePaths.size();
    if (shardCount > 0) {
        // This shard's share of the sorted list: every process sorts alike, whatever the shell gave.
        std::sort(scenePaths.begin(), scenePaths.end());
        std::vector<std::string> share;
        for (size_t k = size_t(shardIndex); k < scenePaths.size(); k += size_t(shardCount)) share.push_back(scenePaths[k]);
        std::fprintf(stderr, "render: shard %ld of %ld: %zu of %zu scenes\n", shardIndex, shardCount, share.size(), listed);
        scenePaths = std::move(share);
        if (scenePaths.empty()) return std::fprintf(stderr, "render: 0 rendered, 0 failed\n"), ok;
    }
    // One scene and -o DIR/ (a trailing slash, or an existing folder): DIR/<name>.png.
    std::error_code isDir;
    bool intoFolder = !many && outPath != "-" && (outPath.back() == '/' || std::filesystem::is_directory(outPath, isDir));
    if (intoFolder && scenePaths[0] == "-")
        return std::fprintf(stderr, "render: standard input (-) names no file in %s: give -o OUT.png\n", outPath.c_str()), usage;
    if (many && outPath == "-") return std::fprintf(stderr, "render: several scenes cannot all go to standard output: give -o DIR\n"), usage;
    many = many || intoFolder;
    std::vector<std::string> outPaths;
    std::set<std::string> names;
    for (const std::string& scene : scenePaths) {
        if (!many) {
            outPaths.push_back(outPath);
            break;
        }
        if (scene == "-") return std::fprintf(stderr, "render: standard input (-) names no output file: give it alone\n"), usage;
        std::string name = std::filesystem::path(scene).stem().string() + ".png";
        if (!names.insert(name).second) return std::fprintf(stderr, "render: two scenes would both be written to %s\n", name.c_str()), usage;
        outPaths.push_back((std::filesystem::path(outPath) / name).string());
    }
    std::error_code ec;
    if (many && !std::filesystem::create_directories(outPath, ec) && ec)
        return std::fprintf(stderr, "render: cannot create %s: %s\n", outPath.c_str(), ec.message().c_str()), usage;
    // Frame buffers reused from the heap across a batch, not faulted in afresh (see WorkerMain.cpp).
    mallopt(M_MMAP_THRESHOLD, 32 << 20);
    mallopt(M_TRIM_THRESHOLD, 128 << 20);
    // A batch rasterises on this thread unless LP_NUM_THREADS says otherwise: with rasteriser
    // threads, Mesa 22.3's llvmpipe corrupts the heap about once in a million frames under load
    // (server/ContainerLimits.h, workerShape). --shard runs batches side by side instead.
    if (many) setenv("LP_NUM_THREADS", "0", 0);
    GlRenderer renderer; // eglInitialize, once for every scene
    int status = ok;
    size_t rendered = 0, failed = 0;
    Progress progress(scenePaths.size());
    auto fail = [&](int code) { status = std::max(status, code), ++failed; };
    for (size_t k = 0; k < scenePaths.size(); ++k) {
        progress.at(k, scenePaths[k]);
        std::string prefix = many ? scenePaths[k] + ": " : "";
        std::string body;
        if (!readInput(scenePaths[k], body)) {
            progress.clear();
            std::fprintf(stderr, "render: cannot read %s\n", scenePaths[k].c_str());
            fail(many ? invalidInput : usage);
            continue;
        }
        JobResult job = runJob(renderer, body);
        if (!job.ok()) {
            progress.clear();
            printProblems(job, prefix);
            fail(invalidInput);
            continue;
        }
        if (!job.views.empty()) { // several images (format 1.1): OUT.<view>.<buffer>.png each
            if (outPaths[k] == "-") {
                progress.clear();
                std::fprintf(stderr, "%srender: this scene gives several images (views or buffers), which cannot all go to standard output: give -o OUT.png\n",
                             prefix.c_str());
                fail(many ? invalidInput : usage);
                continue;
            }
            std::string stem = outPaths[k];
            if (stem.size() > 4 && stem.compare(stem.size() - 4, 4, ".png") == 0) stem.resize(stem.size() - 4);
            for (const EncodedView& view : job.views)
                for (const auto& [buffer, png] : view.pngs) {
                    std::string path = stem + "." + view.name + "." + bufferName(buffer) + ".png";
                    if (!writeFile(path, png)) return progress.clear(), std::fprintf(stderr, "render: cannot write %s\n", path.c_str()), usage;
                }
        } else if (outPaths[k] == "-") { // -o -: the PNG on standard output
            if (std::fwrite(job.png.data(), 1, job.png.size(), stdout) != job.png.size() || std::fflush(stdout) != 0)
                return std::fprintf(stderr, "render: cannot write to standard output\n"), usage;
        } else if (!writeFile(outPaths[k], job.png)) {
            return progress.clear(), std::fprintf(stderr, "render: cannot write %s\n", outPaths[k].c_str()), usage;
        }
        ++rendered;
        if (args.timings) {
            progress.clear();
            std::fprintf(stderr, "%sparse %.2f upload %.2f draw %.2f readback %.2f encode %.2f ms (%s)\n", prefix.c_str(), job.parseMs, job.stages.uploadMs,
                         job.stages.drawMs, job.stages.readbackMs, job.encodeMs, renderer.description().c_str());
        }
    }
    progress.clear();
    std::fprintf(stderr, "render: %zu rendered, %zu failed\n", rendered, failed);
    return status;
}

int validate(const ValidateArgs& args) {
    bool allValid = true, many = args.scenes.size() > 1;
    for (const std::string& path : args.scenes) {
        std::string body;
        if (!readInput(path, body)) return std::fprintf(stderr, "validate: cannot read %s\n", path.c_str()), usage;
        ParseResult parsed = parseScene(body);
        if (parsed.ok()) {
            // Mesh files too: their content is part of the scene's validity.
            std::vector<Problem> problems = importMeshFiles(*parsed.value);
            if (!problems.empty()) parsed.value.reset(), parsed.problems = std::move(problems);
        }
        std::string prefix = many ? path + ": " : "";
        JobResult failure = parsed.ok() ? JobResult{} : failureOf(parsed);
        allValid = allValid && parsed.ok();
        if (args.json) {
            nlohmann::json line = {{"file", path}, {"valid", true}};
            if (!parsed.ok()) {
                line = nlohmann::json::parse(problemResponse(failure.problems, failure.byteOffset).body());
                line["file"] = path;
            }
            std::printf("%s\n", jsonText(line).c_str());
            continue;
        }
        if (parsed.ok()) {
            std::printf("%svalid\n", prefix.c_str());
            continue;
        }
        std::printf("%s%d %s\n", prefix.c_str(), failure.status(), failure.problems.front().title.c_str());
        for (const Problem& p : failure.problems)
            std::fprintf(stderr, "%s  %s: %s\n", prefix.c_str(), p.pointer.empty() ? "(document)" : p.pointer.c_str(), p.detail.c_str());
    }
    return allValid ? ok : invalidInput;
}

int compare(const CompareArgs& args) {
    nlohmann::json request = nlohmann::json::object();
    bool several = args.actual.size() > 1;
    if (std::count(args.actual.begin(), args.actual.end(), "-") + (args.expected == "-") > 1)
        return std::fprintf(stderr, "compare: standard input (-) can be one file only\n"), usage;
    if (args.mask + !args.maskPng.empty() + !args.maskObjects.empty() > 1)
        return std::fprintf(stderr, "compare: give one of --mask, --mask-png and --mask-objects\n"), usage;
    if (args.mask) request["mask"] = true;
    if (!args.maskPng.empty()) {
        std::string png;
        if (!readInput(args.maskPng, png)) return std::fprintf(stderr, "compare: cannot read %s\n", args.maskPng.c_str()), usage;
        request["mask"] = pngDataUri(png);
    }
    if (!args.maskObjects.empty()) {
        nlohmann::json list = nlohmann::json::array();
        for (const std::string& o : args.maskObjects)
            list.push_back(!o.empty() && o.find_first_not_of("0123456789") == std::string::npos && o.size() < 10 ? nlohmann::json(std::stoul(o))
                                                                                                                 : nlohmann::json(o));
        request["mask"] = {{"objects", list}};
    }
    if (args.threshold) request["threshold"] = *args.threshold;
    if (!args.metrics.empty()) request["metrics"] = args.metrics;
    if (args.objects) request["objects"] = true;
    if (!args.pass.empty()) {
        // psnr>=35 → {"psnr": {"min": 35}}: the service checks the quantity's name and the bounds.
        static const std::regex condition(R"(^\s*([a-z_]+)\s*(>=|<=)\s*([-+]?[0-9]*\.?[0-9]+([eE][-+]?[0-9]+)?)\s*$)");
        for (const std::string& text : args.pass) {
            std::smatch m;
            if (!std::regex_match(text, m, condition))
                return std::fprintf(stderr, "compare: --pass takes QUANTITY>=NUMBER or QUANTITY<=NUMBER (e.g. psnr>=35), not \"%s\"\n", text.c_str()), usage;
            request["pass"][m[1].str()][m[2] == ">=" ? "min" : "max"] = std::stod(m[3].str());
        }
    }
    if (!args.heatmap.empty()) {
        if (args.heatmap == "-") return std::fprintf(stderr, "compare: the metrics go to standard output; give --heatmap a file\n"), usage;
        request["heatmap"] = true;
    }
    std::string expected;
    if (!readInput(args.expected, expected)) return std::fprintf(stderr, "compare: cannot read %s\n", args.expected.c_str()), usage;
    if (expected.rfind("\x89PNG", 0) == 0) {
        request["expected"] = pngDataUri(expected);
    } else {
        auto scene = nlohmann::json::parse(expected, nullptr, false);
        if (scene.is_discarded()) return std::fprintf(stderr, "compare: %s is neither a PNG nor JSON\n", args.expected.c_str()), invalidInput;
        request["expected"] = scene; // validated, problems and all, by runCompare
    }
    // Several: a class, each named by its file (the stem, or the path where stems repeat).
    std::set<std::string> stems;
    for (const std::string& path : args.actual) stems.insert(std::filesystem::path(path).stem().string());
    bool byStem = stems.size() == args.actual.size();
    for (const std::string& path : args.actual) {
        std::string actual;
        if (!readInput(path, actual)) return std::fprintf(stderr, "compare: cannot read %s\n", path.c_str()), usage;
        std::string uri = pngDataUri(actual); // whatever the bytes: runCompare says why they are not a PNG
        if (several)
            request["actual"].push_back({{"id", byStem ? std::filesystem::path(path).stem().string() : path}, {"png", uri}});
        else
            request["actual"] = uri;
    }
    GlRenderer renderer;
    JobResult job = runCompare(renderer, jsonText(request));
    if (!job.ok()) {
        printProblems(job);
        return invalidInput;
    }
    auto answer = nlohmann::json::parse(job.json);
    // Heatmaps: one to its file; a class's to DIR/<id>.png each.
    auto writeHeatmap = [&](nlohmann::json& entry, const std::string& path) {
        if (!entry.contains("heatmap")) return true;
        std::string png = decodeDataUri(entry["heatmap"].get<std::string>()).value_or(std::string());
        entry["heatmap"] = path;
        return writeFile(path, png);
    };
    if (!args.heatmap.empty()) {
        std::error_code ec;
        if (several && !std::filesystem::create_directories(args.heatmap, ec) && ec)
            return std::fprintf(stderr, "compare: cannot create %s: %s\n", args.heatmap.c_str(), ec.message().c_str()), usage;
        if (!several && !writeHeatmap(answer, args.heatmap)) return std::fprintf(stderr, "compare: cannot write %s\n", args.heatmap.c_str()), usage;
        if (several)
            for (auto& entry : answer["submissions"]) {
                std::string path = (std::filesystem::path(args.heatmap) / (entry["id"].get<std::string>() + ".png")).string();
                if (!writeHeatmap(entry, path)) return std::fprintf(stderr, "compare: cannot write %s\n", path.c_str()), usage;
            }
        if (!several) answer.erase("heatmap");
    }
    std::puts(jsonText(answer, 2).c_str());
    bool failedVerdict = several ? answer["summary"].value("failed", 0) > 0 : answer.contains("verdict") && !answer["verdict"]["pass"].get<bool>();
    return failedVerdict ? verdictFailed : ok;
}

int version() {
    std::printf("trompe %s\n", TROMPE_BUILD_ID);
    try {
        GlRenderer renderer;
        std::printf("GL_RENDERER %s\nGL_VERSION %s\n", renderer.description().c_str(), renderer.glVersion().c_str());
    } catch (const std::exception& e) {
        std::printf("GL unavailable: %s\n", e.what());
    }
    return ok;
}

} // namespace trompe::app
