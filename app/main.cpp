// The `trompe` command: every subcommand's arguments, read and checked by CLI11, then run.
#include "Commands.h"
#include "protocol/Expected.h"

#include "ServeMain.h"
#include "WorkerMain.h"
#include "server/Log.h"

#include <CLI/CLI.hpp>

#include <cctype>
#include <climits>
#include <cstdio>
#include <string>
#include <vector>

using namespace trompe;

namespace {

const char* exitCodes = "Exit status: 0 done; 1 a scene or comparison has problems (each printed with its JSON Pointer);\n"
                        "2 bad arguments, or a file that cannot be read or written; 3 compare --pass: a verdict failed.\n"
                        "SCENE, EXPECTED and ACTUAL may be - for standard input, and render's -o - writes to standard output.";

// "805306368", "768MiB", "768M", "2GiB", "2G", "64k": bytes, or nothing for anything else.
std::optional<size_t> parseBytes(const std::string& text) {
    char* end = nullptr;
    double v = std::strtod(text.c_str(), &end);
    if (text.empty() || end == text.c_str() || !(v > 0)) return std::nullopt;
    std::string unit = end;
    for (char& c : unit) c = char(std::tolower(static_cast<unsigned char>(c)));
    double scale = unit.empty() || unit == "b"    ? 1
                   : unit == "k" || unit == "kib" ? 1024.0
                   : unit == "m" || unit == "mib" ? 1048576.0
                   : unit == "g" || unit == "gib" ? 1073741824.0
                   : unit == "kb"                 ? 1e3
                   : unit == "mb"                 ? 1e6
                   : unit == "gb"                 ? 1e9
                                                  : 0;
    if (scale == 0 || v * scale > 1e15 || v * scale < 1) return std::nullopt;
    return size_t(v * scale);
}

// A CLI11 check for a byte size ("0" allowed where `zero` says).
CLI::Validator bytesValidator(bool zero) {
    return CLI::Validator(
        [zero](std::string& text) -> std::string {
            if ((zero && text == "0") || parseBytes(text)) return "";
            return "\"" + text + "\" is not a size in bytes (e.g. 805306368, 768MiB, 2G" + (zero ? ", or 0" : "") + ")";
        },
        zero ? "BYTES|0" : "BYTES");
}

// "https://a.example, http://localhost:3000" or "*": each an origin as browsers send it
// (scheme://host[:port], no path), so that the match is a plain comparison.
Expected<std::vector<std::string>> parseCorsOrigins(const std::string& list) {
    std::vector<std::string> out;
    for (size_t start = 0; start <= list.size();) {
        size_t end = std::min(list.find(',', start), list.size());
        std::string origin = list.substr(start, end - start);
        origin.erase(0, origin.find_first_not_of(' '));
        origin.erase(origin.find_last_not_of(' ') + 1);
        size_t scheme = origin.find("://");
        bool wellFormed =
            origin == "*" || (scheme != std::string::npos && scheme > 0 && origin.size() > scheme + 3 && origin.find('/', scheme + 3) == std::string::npos);
        if (!wellFormed) return unexpected("\"" + origin + "\" is not an origin (scheme://host[:port]) or *");
        out.push_back(origin);
        start = end + 1;
    }
    return out;
}

} // namespace

int main(int argc, char** argv) { // NOLINT(bugprone-exception-escape): before the try, only CLI11's set-up
    CLI::App cli{"trompe: a headless render service for JSON scenes (OpenGL on Mesa's llvmpipe), and its commands in-process."};
    cli.footer(exitCodes);
    cli.require_subcommand(1);
    // An option given twice takes its last value, as a wrapper's defaults before "$@" expect
    // (scripts/serve.sh: --port 8080 "$@"); the repeatable ones (--pass, --metrics) say so below.
    cli.option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
    cli.set_version_flag(
        "-V,--version",
        [] {
            trompe::app::version();
            return std::string();
        },
        "Print the build, the GL renderer and GL version (Mesa's), and exit");

    // serve
    ServerConfig config;
    ServeOptions serveOptions;
    std::string maxSceneMemory, renderCache, responseCache, cors, logFormat = "text";
    CLI::App* serve = cli.add_subcommand("serve", "Run the HTTP service (default 127.0.0.1:8080)");
    serve->add_option("--host", config.host, "address to listen on")->capture_default_str();
    serve->add_option("--port", config.port, "port")->check(CLI::Range(0, 65535))->capture_default_str();
    serve
        ->add_option("--workers", config.workers,
                     "render worker processes (default: one per usable CPU, at least 2, or CPUs / --lp-threads; usable: the affinity mask and the cgroup CPU "
                     "quota, printed at start)")
        ->check(CLI::Range(1, 256));
    serve
        ->add_option("--lp-threads", config.lpNumThreads,
                     "llvmpipe rasteriser threads per worker, LP_NUM_THREADS (default 0: each worker rasterises on its own thread; more exposes "
                     "Mesa 22.3's fence race, which corrupts a worker's heap about once in a million frames)")
        ->check(CLI::Range(0, 256))
        ->capture_default_str();
    serve->add_option("--deadline-ms", config.deadlineMs, "a render past this is stopped with 504")->check(CLI::Range(1, 3600000))->capture_default_str();
    serve->add_option("--queue", config.queueLimit, "renders that may wait for a worker; beyond, 503")->check(CLI::Range(0, 100000))->capture_default_str();
    serve->add_option("--max-body", config.maxBodyBytes, "request body limit in bytes; beyond, 413")
        ->check(CLI::Range(size_t(1), size_t(LONG_MAX)))
        ->capture_default_str();
    serve
        ->add_option("--max-scene-memory", maxSceneMemory,
                     "each render's estimated peak memory (framebuffers, triangles, texels, the JSON document); beyond, 422 naming the biggest part "
                     "(default: 2/3 of (memory - 512 MiB) / workers, 128 MiB..2 GiB, the memory being the cgroup's limit where it has one: 512 MiB for "
                     "2 workers in 2 GiB); at least 16 MiB; K, M, G, KiB, MiB, GiB suffixes")
        ->check(bytesValidator(false));
    serve
        ->add_option("--max-connections", config.maxConnections,
                     "open connections; beyond, 503 and close (default: the file descriptor limit less a reserve for workers, at most 4096)")
        ->check(CLI::Range(1, 1000000));
    serve->add_option("--header-timeout-ms", config.headerTimeoutMs, "a request's header, and a keep-alive connection's idle time")
        ->check(CLI::Range(1, 3600000))
        ->capture_default_str();
    serve->add_option("--read-timeout-ms", config.readTimeoutMs, "a request's body, from the end of its header; beyond, 408")
        ->check(CLI::Range(1, 3600000))
        ->capture_default_str();
    serve
        ->add_option("--queue-deadline-ms", config.queueDeadlineMs,
                     "a render no worker has taken by then gets 503 (default: twice --deadline-ms, at least 30000)")
        ->check(CLI::Range(1, 3600000));
    serve
        ->add_option("--drain-grace-ms", config.drainGraceMs,
                     "on SIGTERM/SIGHUP, /readyz is 503 \"draining\" and the listener stays open this long before in-flight work finishes and the "
                     "server exits 0 (SIGINT, or a second signal, skips it)")
        ->check(CLI::Range(0, 3600000))
        ->capture_default_str();
    serve
        ->add_option("--response-cache", responseCache,
                     "finished renders of bodies up to 64 KiB kept for repeats, answered without a worker and served at /v1/renders/<etag>.png "
                     "(default 128 MiB; 0: none)")
        ->check(bytesValidator(true));
    serve
        ->add_option("--render-cache", renderCache,
                     "each worker's meshes, textures and mesh files read, kept across renders and found by their full content (default: a quarter "
                     "of --max-scene-memory, at most 256 MiB, of which mesh files a quarter, at most 64 MiB; 0: none)")
        ->check(bytesValidator(true));
    serve->add_option("--crash-dir", config.crashDir,
                      "a worker that dies by itself (SIGSEGV, SIGABRT...) leaves the bodies of its last 8 jobs there, for reproducing the crash");
    serve
        ->add_option("--log-format", logFormat,
                     "text (one line per request) or json (one object per line: time, level, request_id, method, path, status, ms, stages_ms, "
                     "worker_pid, trace_id from a W3C traceparent header; other events as time, level, msg)")
        ->check(CLI::IsMember({"text", "json"}))
        ->capture_default_str();
    serve->add_option("--cors", cors, "let browser pages from these origins call the API: comma-separated, e.g. https://grader.example.edu, or * for any");
    serve->footer("Environment: TROMPE_TEST_HOOKS=1 enables X-Trompe-Test: crash|hang|throw, and TROMPE_TEST_WORKER_FAILS=1 makes every worker exit "
                  "before its context is up (tests only).");

    // worker (started by serve, not by hand)
    int workerFd = -1;
    JobLimits workerLimits;
    long workerCache = -1;
    CLI::App* worker = cli.add_subcommand("worker", "A render worker: started by serve, talks frames over the Unix socket --fd");
    worker->group("");
    worker->add_option("--fd", workerFd, "the socket")->required()->check(CLI::NonNegativeNumber);
    worker->add_option("--max-scene-memory", workerLimits.maxSceneMemory, "bytes per render (0: no budget)");
    worker->add_option("--render-cache", workerCache, "bytes (-1: the default)");

    // render
    trompe::app::RenderArgs renderArgs;
    CLI::App* render = cli.add_subcommand("render", "Render scenes in-process, no server (several scenes: one GL context)");
    render->add_option("scenes", renderArgs.scenes, "scene files (- for standard input)")->required()->type_name("SCENE.json");
    render->add_option("-o,--output", renderArgs.output, "OUT.png, a folder (DIR/ or an existing one: DIR/<name>.png each), or - for standard output")
        ->required()
        ->type_name("OUT");
    render->add_flag("--timings", renderArgs.timings, "print each scene's stage timings (ms) to standard error");
    render
        ->add_option("--shard", renderArgs.shard,
                     "render only this shard's share: the scenes at positions INDEX, INDEX + COUNT, ... of the list sorted by path, into DIR; "
                     "COUNT alone takes INDEX from JOB_COMPLETION_INDEX (a Kubernetes Indexed Job)")
        ->type_name("INDEX/COUNT");
    render->footer("A scene with several images (format 1.1 views or buffers) writes OUT.<view>.<buffer>.png (or DIR/<name>.<view>.<buffer>.png) each. "
                   "A scene with problems is reported with its file name and the others are still rendered (exit status 1). With several scenes on a "
                   "terminal, progress is shown on standard error; a last line \"render: N rendered, M failed\" always is.");

    // validate
    trompe::app::ValidateArgs validateArgs;
    std::string validateFormat = "text";
    CLI::App* validate = cli.add_subcommand("validate", "Check scenes: every problem with its JSON Pointer");
    validate->add_option("scenes", validateArgs.scenes, "scene files (- for standard input)")->required()->type_name("SCENE.json");
    validate
        ->add_option("--format", validateFormat,
                     "text: \"valid\" or the status and title on standard output, every problem on standard error (prefixed by the file name "
                     "with several); json: one line per file on standard output, the service's problem+json with \"file\" added, or "
                     "{\"file\", \"valid\": true}")
        ->check(CLI::IsMember({"text", "json"}))
        ->capture_default_str();

    // compare
    trompe::app::CompareArgs compareArgs;
    double threshold = 0;
    CLI::App* compare = cli.add_subcommand("compare", "Score images against a reference scene or PNG, as POST /v1/compare (JSON on standard output)");
    compare->add_option("expected", compareArgs.expected, "the reference: a scene (rendered in-process) or a PNG")->required()->type_name("EXPECTED");
    compare->add_option("actual", compareArgs.actual, "the image scored, or several (a class: each named by its file)")->required()->type_name("ACTUAL.png");
    auto* maskFlag = compare->add_flag("--mask", compareArgs.mask, "only the reference's object pixels");
    auto* maskPng = compare->add_option("--mask-png", compareArgs.maskPng, "only where this PNG is white (red and alpha >= 128)")->type_name("MASK.png");
    auto* maskObjects = compare->add_option("--mask-objects", compareArgs.maskObjects, "only these objects' pixels, by index or name")
                            ->delimiter(',')
                            ->allow_extra_args(false)
                            ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
                            ->type_name("I,NAME,...");
    maskFlag->excludes(maskPng)->excludes(maskObjects);
    maskPng->excludes(maskObjects);
    compare->add_option("--threshold", threshold, "pixels_over counts pixels where some channel differs by more (a fraction of full scale; default 8/255)")
        ->check(CLI::Validator(
            [](std::string& text) -> std::string {
                char* end = nullptr;
                double t = std::strtod(text.c_str(), &end);
                if (text.empty() || *end || !(t >= 0 && t <= 1)) return "--threshold takes a number in 0..1 (a fraction of full scale), not \"" + text + "\"";
                return "";
            },
            "0..1"));
    compare->add_option("--metrics", compareArgs.metrics, "rmse, psnr, ssim, max_abs, mean_abs, tolerant_mean_abs, pixels_over (default: all)")
        ->delimiter(',')
        ->allow_extra_args(false)
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
        ->check(CLI::IsMember({"rmse", "psnr", "ssim", "max_abs", "mean_abs", "tolerant_mean_abs", "pixels_over"}))
        ->type_name("M,...");
    compare->add_option("--heatmap", compareArgs.heatmap, "write the differences: a PNG file for one ACTUAL, a folder (DIR/<id>.png) for several")
        ->type_name("OUT");
    compare->add_flag("--objects", compareArgs.objects, "scores per object of a reference scene, keyed by name or index");
    compare->add_option("--pass", compareArgs.pass, "a pass condition, QUANTITY>=N or QUANTITY<=N (repeatable); a failed verdict exits 3")
        ->allow_extra_args(false)
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
        ->type_name("COND");

    try {
        cli.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return cli.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return cli.exit(e);
    } catch (const CLI::CallForVersion&) {
        return 0; // printed by the version flag's function
    } catch (const CLI::ParseError& e) {
        cli.exit(e); // the message, on standard error
        return trompe::app::usage;
    }
    try {
        if (*serve) {
            if (!maxSceneMemory.empty()) {
                config.maxSceneMemory = *parseBytes(maxSceneMemory);
                serveOptions.maxSceneMemoryGiven = true;
                if (config.maxSceneMemory < (size_t(16) << 20))
                    return std::fprintf(stderr, "--max-scene-memory: %s is below 16 MiB, too little for any render\n", maxSceneMemory.c_str()), 2;
            }
            if (!renderCache.empty()) serveOptions.renderCacheBytes = renderCache == "0" ? 0 : *parseBytes(renderCache);
            if (!responseCache.empty()) config.responseCacheBytes = responseCache == "0" ? 0 : *parseBytes(responseCache);
            if (!cors.empty()) {
                Expected<std::vector<std::string>> origins = parseCorsOrigins(cors);
                if (!origins) return std::fprintf(stderr, "--cors: %s\n", origins.error().c_str()), 2;
                config.corsOrigins = std::move(origins).value();
            }
            setLogFormat(logFormat == "json" ? LogFormat::Json : LogFormat::Text);
            return runServe(config, serveOptions);
        }
        if (*worker) return runWorker(workerFd, workerLimits, workerCache);
        if (*render) return trompe::app::render(renderArgs);
        if (*validate) {
            validateArgs.json = validateFormat == "json";
            return trompe::app::validate(validateArgs);
        }
        if (*compare) {
            if (compare->count("--threshold")) compareArgs.threshold = threshold;
            return trompe::app::compare(compareArgs);
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "trompe %s: %s\n", cli.get_subcommands().front()->get_name().c_str(), e.what());
        return 1;
    }
    return trompe::app::usage;
}
