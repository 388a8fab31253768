// The real build/trompe serve on a free loopback port: renders, keep-alive, error statuses,
// crashing and overrunning workers, a full queue, concurrent clients, and the drain on SIGTERM.
#include "assets/Base64.h"
#include "assets/MeshImport.h"
#include "assets/PngCodec.h"
#include "protocol/SceneParser.h"
#include "renderer/GlRenderer.h"
#include "server/Router.h"
#include "support/SceneSupport.h"
#include "support/ServerProcess.h"

#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <future>
#include <set>
#include <spawn.h>
#include <sstream>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

extern char** environ;

using namespace trompe;
using namespace trompe::test;
namespace asio = boost::asio;
namespace beast = boost::beast;
using tcp = asio::ip::tcp;
using Clock = std::chrono::steady_clock;

class ServerIntegrationTest : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        // No response cache: these tests send the same scenes again to see what the workers do. The
        // deadline leaves a worker's first comparison room to load the codec module on a loaded
        // 2-core machine (4.6 s seen with a build running beside the suite).
        server =
            std::make_unique<Server>(std::vector<std::string>{"--workers", "2", "--deadline-ms", "6000", "--max-body", "1000000", "--response-cache", "0"});
    }
    static void TearDownTestSuite() { server.reset(); }
    static std::unique_ptr<Server> server;
};
std::unique_ptr<Server> ServerIntegrationTest::server;

TEST_F(ServerIntegrationTest, RendersTheSameImageAsTheInProcessRenderer) {
    std::string scene = readFile(std::string(TROMPE_SOURCE_DIR) + "/examples/phong-sphere.json");
    Response r = post(server->port(), scene);
    ASSERT_EQ(r.result_int(), 200) << r.body();
    EXPECT_EQ(r[http::field::content_type], "image/png");
    EXPECT_FALSE(r[http::field::etag].empty());
    EXPECT_EQ(r[http::field::vary], "Accept");
    EXPECT_NE(std::string(r["Server-Timing"]).find("encode;dur="), std::string::npos);
    EXPECT_FALSE(r["X-Request-Id"].empty());
    auto served = decodePng(r.body());
    ASSERT_TRUE(served);
    GlRenderer local;
    RenderResult direct = local.render(*parseScene(scene).value);
    EXPECT_EQ(served->pixels, direct.image.pixels) << "workers render what `trompe render` renders";
}

// Format 1.2's 16-bit colour and uv buffer through the service: a 16-bit PNG as the in-process
// renderer makes it, and in a multipart answer of several views each part at its own depth.
TEST_F(ServerIntegrationTest, SixteenBitColourAndTheUvBufferAreServedAsSixteenBitPngs) {
    std::string scene = readFile(std::string(TROMPE_SOURCE_DIR) + "/examples/phong-sphere.json");
    auto j = nlohmann::json::parse(scene);
    j["version"] = 1.2;
    j["output"]["bit_depth"] = 16;
    Response r = post(server->port(), j.dump());
    ASSERT_EQ(r.result_int(), 200) << r.body();
    auto served = decodePng(r.body(), true);
    ASSERT_TRUE(served);
    EXPECT_EQ(served->bitDepth, 16);
    GlRenderer local;
    Scene parsed = *parseScene(j.dump()).value;
    EXPECT_EQ(served->pixels, local.render(parsed).image.pixels);
    j["output"]["buffers"] = {"color", "uv"};
    j["views"] = {{{"name", "front"}, {"camera", {{"eye", {0, 0, 4}}}}}, {{"name", "side"}, {"camera", {{"eye", {4, 1, 0}}}}}};
    j.erase("camera");
    Response parts = post(server->port(), j.dump(), {{"Accept", "multipart/mixed"}});
    ASSERT_EQ(parts.result_int(), 200) << parts.body();
    const std::string& body = parts.body();
    size_t pngs = 0;
    for (size_t at = body.find("\x89PNG"); at != std::string::npos; at = body.find("\x89PNG", at + 1), ++pngs)
        EXPECT_EQ(int(uint8_t(body[at + 24])), 16) << "part " << pngs << ": IHDR bit depth";
    EXPECT_EQ(pngs, 4u) << "two views, colour and uv each";
    EXPECT_NE(body.find("name=\"side.uv\""), std::string::npos);
}

TEST_F(ServerIntegrationTest, JsonRepresentationAndStableEtags) {
    std::string scene = smallScene(64);
    Response png = post(server->port(), scene);
    Response png2 = post(server->port(), scene);
    Response json = post(server->port(), scene, {{"Accept", "application/json"}});
    ASSERT_EQ(json.result_int(), 200);
    EXPECT_EQ(png.body(), png2.body()) << "the same scene gives the same bytes";
    EXPECT_EQ(png[http::field::etag], png2[http::field::etag]);
    EXPECT_NE(png[http::field::etag], json[http::field::etag]);
    auto j = nlohmann::json::parse(json.body());
    EXPECT_EQ(j["png"], "data:image/png;base64," + base64Encode(png.body()));
    EXPECT_EQ(j["stats"]["width"], 64);
    EXPECT_NE(post(server->port(), smallScene(65))[http::field::etag], png[http::field::etag]);
    // The ETag hashes the scene with defaults applied: the same scene spelled out (defaults
    // written, 64.0 for 64, other key order and whitespace) is the same resource.
    std::string spelledOut = R"({"objects": [{"mesh": "b", "material": "m", "visible": true, "cull": "none"}], "version": 1,
        "output": {"height": 64.0, "width": 64, "samples": 1, "background": [0, 0, 0, 1], "channels": 4},
        "camera": {"eye": [0, 0, 5], "fov_y": 45, "near": "auto"},
        "lights": [{"type": "ambient", "color": [0.1, 0.1, 0.1]}, {"type": "point", "position": [3, 3, 5], "color": [1, 1, 1]}],
        "materials": {"m": {"diffuse": [0.2, 0.5, 0.8], "ambient": [0.2, 0.5, 0.8], "specular": [1, 1, 1], "shininess": 32}},
        "meshes": {"b": {"primitive": "sphere", "slices": 24, "stacks": 12, "radius": 1}}, "shading": "phong"})";
    Response same = post(server->port(), spelledOut);
    ASSERT_EQ(same.result_int(), 200) << same.body();
    EXPECT_EQ(same.body(), png.body());
    EXPECT_EQ(same[http::field::etag], png[http::field::etag]);
    // Each of those renders is in the job-duration histogram (other tests share the server: at least).
    std::string metrics = Client(server->port()).request(http::verb::get, "/metrics").body();
    auto at = metrics.find("trompe_job_duration_seconds_count{kind=\"render\"} ");
    ASSERT_NE(at, std::string::npos) << metrics;
    EXPECT_GE(std::stoi(metrics.substr(at + std::strlen("trompe_job_duration_seconds_count{kind=\"render\"} "))), 5);
}

TEST_F(ServerIntegrationTest, KeepAliveServesManyRequestsOnOneConnection) {
    Client c(server->port());
    for (int i = 0; i < 5; ++i) {
        Response r = c.request(http::verb::post, "/v1/render", smallScene(32 + i));
        ASSERT_EQ(r.result_int(), 200);
        EXPECT_TRUE(r.keep_alive());
        EXPECT_EQ(decodePng(r.body())->width, 32 + i);
        EXPECT_EQ(c.request(http::verb::get, "/healthz").result_int(), 200);
    }
}

TEST_F(ServerIntegrationTest, ErrorStatusesAreProblemJsonWithPointers) {
    unsigned short port = server->port();
    Response bad = post(port, R"({"version": 1, "meshes": )");
    EXPECT_EQ(bad.result_int(), 400);
    EXPECT_TRUE(problemOf(bad).contains("offset"));
    Response invalid = post(port, R"({"version": 1, "meshes": {"b": {"primitive": "cube", "size": -1}}, "objects": [{"mesh": "b"}]})");
    EXPECT_EQ(invalid.result_int(), 422);
    EXPECT_EQ(problemOf(invalid)["pointer"], "/meshes/b/size");
    // A texture whose image is not a PNG though it says so: 422 at its source, from the worker.
    Response badImage = post(port, R"({"version": 1, "textures": {"c": {"source": {"image": "data:image/png;base64,R0lGODlh"}}},
        "materials": {"m": {"texture": "c"}}, "meshes": {"b": {"primitive": "cube"}}, "objects": [{"mesh": "b", "material": "m"}]})");
    EXPECT_EQ(badImage.result_int(), 422);
    EXPECT_EQ(problemOf(badImage)["pointer"], "/textures/c/source");
    // A mesh file the library rejects: 422 at its data, and the worker goes on.
    Response badFile = post(port, R"({"version": 1, "meshes": {"b": {"format": "obj", "data": "v 0 0 0\n"}}, "objects": [{"mesh": "b"}]})");
    EXPECT_EQ(badFile.result_int(), 422);
    EXPECT_EQ(problemOf(badFile)["pointer"], "/meshes/b/data");
    // A texture embedded in an OBJ whose MTL names an image the mesh's files lack: 422 at the source.
    Response missingImage = post(port, R"({"version": 1, "textures": {"c": {"source": {"embedded": {"mesh": "b"}}}},
        "materials": {"m": {"texture": "c"}}, "objects": [{"mesh": "b", "material": "m"}],
        "meshes": {"b": {"format": "obj", "data": "mtllib b.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nusemtl w\nf 1/1 2/2 3/3\n",
                         "files": {"b.mtl": "newmtl w\nmap_Kd w.png\n"}}}})");
    EXPECT_EQ(missingImage.result_int(), 422);
    EXPECT_EQ(problemOf(missingImage)["pointer"], "/textures/c/source/embedded");
    EXPECT_EQ(post(port, smallScene(8)).result_int(), 200);
    EXPECT_EQ(post(port, "{}", {{"Content-Type", "text/plain"}}).result_int(), 415);
    EXPECT_EQ(post(port, smallScene(8), {{"Accept", "text/html"}}).result_int(), 406);
    Client c(port);
    EXPECT_EQ(c.request(http::verb::get, "/nope").result_int(), 404);
    EXPECT_EQ(c.request(http::verb::get, "/v1/render").result_int(), 405);
    EXPECT_EQ(c.request(http::verb::get, "/v1/examples/phong-sphere").result_int(), 200);
    Response id = c.request(http::verb::get, "/healthz", "", {{"X-Request-Id", "grader-42"}});
    EXPECT_EQ(id["X-Request-Id"], "grader-42");
}

TEST_F(ServerIntegrationTest, OversizedBodiesAre413FromContentLengthAlone) {
    Client c(server->port());
    // Declare 2 MB against a 1 MB limit and send none of it: the answer must not wait for the body.
    std::string head = "POST /v1/render HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\nContent-Length: 2000000\r\n\r\n";
    asio::write(c.stream().socket(), asio::buffer(head));
    Response r = c.read();
    EXPECT_EQ(r.result_int(), 413);
    EXPECT_EQ(problemOf(r)["status"], 413);
    // And a chunked body that grows past the limit is cut off the same way.
    Client d(server->port());
    std::string chunked = "POST /v1/render HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\nTransfer-Encoding: chunked\r\n\r\n";
    asio::write(d.stream().socket(), asio::buffer(chunked));
    std::string chunk(600000, ' ');
    for (int i = 0; i < 2; ++i) {
        std::ostringstream size;
        size << std::hex << chunk.size() << "\r\n";
        boost::system::error_code ec;
        asio::write(d.stream().socket(), asio::buffer(size.str() + chunk + "\r\n"), ec);
    }
    EXPECT_EQ(d.read().result_int(), 413);
}

TEST_F(ServerIntegrationTest, UnreadableRequestsGetProblemsWithTheirOwnRequestIds) {
    std::set<std::string> ids;
    auto rawAnswer = [&](const std::string& bytes) {
        Client c(server->port());
        boost::system::error_code ec;
        asio::write(c.stream().socket(), asio::buffer(bytes), ec);
        Response r = c.read();
        EXPECT_EQ(r[http::field::content_type], "application/problem+json");
        std::string id(r["X-Request-Id"]);
        EXPECT_EQ(id.size(), 16u) << "a generated id, not a placeholder: " << id;
        ids.insert(id);
        return r.result_int();
    };
    EXPECT_EQ(rawAnswer("GET /healthz HTTP/1.1\r\nHost: x\r\nX-Big: " + std::string(70000, 'a') + "\r\n\r\n"), 431);
    EXPECT_EQ(rawAnswer("GARBAGE\r\n\r\n"), 400);
    EXPECT_EQ(ids.size(), 2u) << "each answer its own id";
    EXPECT_EQ(post(server->port(), smallScene(8)).result_int(), 200) << "and the service goes on";
}

TEST_F(ServerIntegrationTest, ACrashingWorkerCostsOnlyItsRequest) {
    Response crashed = post(server->port(), smallScene(16), {{"X-Trompe-Test", "crash"}});
    EXPECT_EQ(crashed.result_int(), 500);
    EXPECT_EQ(problemOf(crashed)["status"], 500);
    EXPECT_EQ(problemOf(crashed)["detail"], "the worker process was killed by SIGABRT during the render; it has been replaced") << "why, when it is known";
    for (int i = 0; i < 4; ++i) EXPECT_EQ(post(server->port(), smallScene(24)).result_int(), 200) << "after the crash, request " << i;
}

// With one worker, nothing else can serve the next request: the pool must replace the crashed
// one, count the crash and become ready again.
TEST(ServerCrashIntegrationTest, TheOnlyWorkerIsReplacedCountedAndReadyAgain) {
    Server s({"--workers", "1"});
    ASSERT_EQ(metric(s.port(), "trompe_worker_crashes_total"), 0);
    ASSERT_EQ(metric(s.port(), "trompe_workers_started_total"), 1);
    EXPECT_EQ(post(s.port(), smallScene(16), {{"X-Trompe-Test", "crash"}}).result_int(), 500);
    Response next = post(s.port(), smallScene(24));
    EXPECT_EQ(next.result_int(), 200) << "the request after the crash is served by the replacement";
    EXPECT_EQ(next[http::field::content_type], "image/png");
    EXPECT_EQ(metric(s.port(), "trompe_worker_crashes_total"), 1);
    EXPECT_EQ(metric(s.port(), "trompe_workers_started_total"), 2);
    Client c(s.port());
    Response ready = c.request(http::verb::get, "/readyz");
    EXPECT_EQ(ready.result_int(), 200);
    EXPECT_EQ(nlohmann::json::parse(ready.body())["workers_ready"], 1);
}

TEST_F(ServerIntegrationTest, MetricsCarryTheBuildAndEachProcesssMemoryFdsAndCpu) {
    Client c(server->port());
    // Both workers up (the crash test before replaced one; its replacement may still be starting).
    for (int i = 0; i < 200; ++i) {
        Response ready = c.request(http::verb::get, "/readyz");
        if (ready.result_int() == 200 && nlohmann::json::parse(ready.body())["workers_ready"] == 2) break;
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    std::string body = c.request(http::verb::get, "/metrics").body();
    EXPECT_NE(body.find("trompe_build_info{version=\""), std::string::npos);
    EXPECT_GT(metric(server->port(), "process_resident_memory_bytes"), 4e6);
    EXPECT_GT(metric(server->port(), "process_open_fds"), 3);
    EXPECT_GE(metric(server->port(), "process_cpu_seconds_total"), 0);
    // One line per worker (2 here), each a live process with its GL context (tens of MB).
    for (const char* name : {"trompe_worker_resident_memory_bytes{", "trompe_worker_open_fds{", "trompe_worker_cpu_seconds_total{"}) {
        size_t lines = 0;
        for (size_t at = body.find(std::string("\n") + name); at != std::string::npos; at = body.find(std::string("\n") + name, at + 1)) {
            ++lines;
            double value = std::stod(body.substr(body.find("} ", at) + 2));
            if (std::string(name).find("resident") != std::string::npos) {
                EXPECT_GT(value, 20e6) << name;
            }
            if (std::string(name).find("fds") != std::string::npos) {
                EXPECT_GT(value, 2) << name;
            }
        }
        EXPECT_EQ(lines, 2u) << name;
    }
}

TEST_F(ServerIntegrationTest, AnOverrunningRenderGets504AndTheServiceGoesOn) {
    auto start = Clock::now();
    Response late = post(server->port(), smallScene(16), {{"X-Trompe-Test", "hang"}});
    double seconds = std::chrono::duration<double>(Clock::now() - start).count();
    EXPECT_EQ(late.result_int(), 504);
    EXPECT_GE(seconds, 5.9);
    EXPECT_LT(seconds, 14);
    for (int i = 0; i < 4; ++i) EXPECT_EQ(post(server->port(), smallScene(24)).result_int(), 200);
}

TEST_F(ServerIntegrationTest, ConcurrentClientsAllGetTheirOwnImages) {
    std::vector<std::future<bool>> results;
    for (int t = 0; t < 6; ++t)
        results.push_back(std::async(std::launch::async, [t] {
            Client c(server->port());
            for (int i = 0; i < 3; ++i) {
                int size = 40 + 7 * t + i;
                Response r = c.request(http::verb::post, "/v1/render", smallScene(size));
                if (r.result_int() != 200) return false;
                auto image = decodePng(r.body());
                if (!image || image->width != size || image->height != size) return false;
                if (image->at(size / 2, size / 2)[2] < 100) return false; // the blue sphere is there
            }
            return true;
        }));
    for (auto& r : results) EXPECT_TRUE(r.get());
}

TEST(ServerQueueIntegrationTest, AFullQueueGets503WithRetryAfter) {
    Server s({"--workers", "1", "--queue", "1", "--deadline-ms", "1500"});
    auto hung = std::async(std::launch::async, [&] { return post(s.port(), smallScene(16), {{"X-Trompe-Test", "hang"}}).result_int(); });
    s.waitForInFlight(1);
    auto queued = std::async(std::launch::async, [&] { return post(s.port(), smallScene(16)).result_int(); });
    s.waitForInFlight(2);
    Response full = post(s.port(), smallScene(16));
    EXPECT_EQ(full.result_int(), 503);
    EXPECT_EQ(full[http::field::retry_after], "1");
    // An invalid scene does not need a worker: its 422 comes at once, full queue or not.
    Response invalid = post(s.port(), R"({"version": 1, "meshes": {"b": {"primitive": "cube", "size": -1}}, "objects": [{"mesh": "b"}]})");
    EXPECT_EQ(invalid.result_int(), 422);
    EXPECT_EQ(problemOf(invalid)["pointer"], "/meshes/b/size");
    EXPECT_EQ(hung.get(), 504);
    EXPECT_EQ(queued.get(), 200) << "the queued job runs on the replacement worker";
}

TEST(ServerCorsIntegrationTest, AllowedOriginsCanReadRendersAndProblems) {
    Server s({"--workers", "1", "--cors", "https://grader.example.edu, http://localhost:3000"});
    Response render = post(s.port(), smallScene(8), {{"Origin", "http://localhost:3000"}});
    EXPECT_EQ(render.result_int(), 200);
    EXPECT_EQ(render[http::field::access_control_allow_origin], "http://localhost:3000");
    EXPECT_EQ(render[http::field::vary], "Accept, Origin");
    Response problem = post(s.port(), "{", {{"Origin", "https://grader.example.edu"}});
    EXPECT_EQ(problem.result_int(), 400);
    EXPECT_EQ(problem[http::field::access_control_allow_origin], "https://grader.example.edu") << "errors too, or the page cannot read why";
    EXPECT_EQ(post(s.port(), smallScene(8), {{"Origin", "https://evil.example"}}).count(http::field::access_control_allow_origin), 0u);
    Client c(s.port());
    Response preflight =
        c.request(http::verb::options, "/v1/render", "", {{"Origin", "https://grader.example.edu"}, {"Access-Control-Request-Method", "POST"}});
    EXPECT_EQ(preflight.result_int(), 204);
    EXPECT_EQ(preflight[http::field::access_control_allow_origin], "https://grader.example.edu");
    EXPECT_EQ(preflight[http::field::access_control_allow_methods], "POST, OPTIONS");
}

TEST(ServerCorsIntegrationTest, ABadOriginListIsRefusedAtStart) {
    int status = std::system(("timeout 10 " + std::string(TROMPE_BINARY) + " serve --port 0 --cors https://a.example/path 2> /dev/null").c_str());
    EXPECT_EQ(WEXITSTATUS(status), 2);
}

TEST(ServerDrainIntegrationTest, SigtermFinishesInFlightRendersThenExits) {
    Server s({"--workers", "1", "--drain-grace-ms", "200"});
    // Big enough (2048², 4× MSAA) to still be running when the signal arrives.
    std::string big =
        R"({"version": 1, "output": {"width": 2048, "height": 2048, "samples": 4}, "meshes": {"b": {"primitive": "sphere", "slices": 256, "stacks": 128}}, "objects": [{"mesh": "b"}]})";
    auto inFlight = std::async(std::launch::async, [&] { return post(s.port(), big).result_int(); });
    s.waitForInFlight(1);
    int status = s.stopAndWait();
    EXPECT_EQ(inFlight.get(), 200);
    EXPECT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 0);
}

TEST_F(ServerIntegrationTest, CompareScoresAnImageAgainstAReferenceSceneOrPng) {
    using nlohmann::json;
    unsigned short port = server->port();
    auto compare = [&](const json& body) {
        Client c(port);
        return c.request(http::verb::post, "/v1/compare", body.dump());
    };
    std::string reference = smallScene(32);
    std::string student = smallScene(32, R"(, "lights": [{"type": "directional", "direction": [0, 0, -1]}])");
    Response rendered = post(port, reference), other = post(port, student);
    ASSERT_EQ(rendered.result_int(), 200);
    ASSERT_EQ(other.result_int(), 200);
    std::string referencePng = "data:image/png;base64," + trompe::testing::base64(rendered.body());
    std::string studentPng = "data:image/png;base64," + trompe::testing::base64(other.body());

    // The scene against its own render: identical (the same scene on the same build gives the same bytes).
    Response same = compare({{"expected", json::parse(reference)}, {"actual", referencePng}});
    ASSERT_EQ(same.result_int(), 200) << same.body();
    EXPECT_EQ(same[http::field::content_type], "application/json");
    json m = json::parse(same.body());
    EXPECT_EQ(m["width"], 32);
    EXPECT_EQ(m["pixels"], 32 * 32);
    EXPECT_EQ(m["rmse"], 0.0);
    EXPECT_TRUE(m["psnr"].is_null());
    EXPECT_DOUBLE_EQ(m["ssim"].get<double>(), 1.0);
    EXPECT_EQ(m["max_abs"], 0);
    EXPECT_EQ(m["pixels_over"], 0);

    // A student's render lit differently: worse on every metric, a heatmap of the same size, and
    // with the mask only the sphere's pixels count.
    Response differs = compare({{"expected", referencePng}, {"actual", studentPng}, {"heatmap", true}});
    ASSERT_EQ(differs.result_int(), 200) << differs.body();
    json d = json::parse(differs.body());
    EXPECT_GT(d["rmse"].get<double>(), 0.01);
    EXPECT_LT(d["psnr"].get<double>(), 40);
    EXPECT_LT(d["ssim"].get<double>(), 1.0);
    EXPECT_GT(d["pixels_over"].get<int>(), 0);
    std::string heatmap = d["heatmap"].get<std::string>();
    Expected<std::string> bytes = decodeDataUri(heatmap);
    ASSERT_TRUE(bytes);
    auto heat = decodePng(*bytes);
    ASSERT_TRUE(heat.has_value());
    EXPECT_EQ(heat->width, 32);
    Response masked = compare({{"expected", json::parse(reference)}, {"actual", studentPng}, {"mask", true}, {"metrics", {"max_abs", "pixels_over"}}});
    ASSERT_EQ(masked.result_int(), 200) << masked.body();
    json k = json::parse(masked.body());
    // The unit sphere 5 away with fov 45: a disc of radius 16·tan(asin(1/5))/tan(22.5°) = 7.81 px.
    double disc = 3.14159265 * std::pow(16 * std::tan(std::asin(0.2)) / std::tan(22.5 * 3.14159265 / 180), 2);
    EXPECT_NEAR(k["pixels"].get<double>(), disc, 0.05 * disc) << "the background is not an object pixel";
    EXPECT_FALSE(k.contains("rmse")) << "only the metrics asked for";
    EXPECT_EQ(k["max_abs"], d["max_abs"]) << "every difference is on the sphere";
    // A PNG reference masks by its alpha: rendered over a transparent background it gives the same
    // object pixels as the scene; an opaque one cannot say which pixels are objects (422 at /mask).
    json clearScene = json::parse(reference);
    clearScene["output"]["background"] = {0, 0, 0, 0};
    clearScene["output"]["channels"] = 4;
    Response clear = post(port, clearScene.dump());
    ASSERT_EQ(clear.result_int(), 200) << clear.body();
    Response byAlpha = compare(
        {{"expected", "data:image/png;base64," + trompe::testing::base64(clear.body())}, {"actual", studentPng}, {"mask", true}, {"metrics", {"max_abs"}}});
    ASSERT_EQ(byAlpha.result_int(), 200) << byAlpha.body();
    EXPECT_EQ(json::parse(byAlpha.body())["pixels"], k["pixels"]);
    // A verdict: every pass condition on the answer's values, the failed ones listed with their values.
    Response strict = compare({{"expected", referencePng},
                               {"actual", studentPng},
                               {"metrics", {"rmse"}},
                               {"pass", {{"psnr", {{"min", 100}}}, {"pixels_over_fraction", {{"max", 1}}}}}});
    ASSERT_EQ(strict.result_int(), 200) << strict.body();
    json sv = json::parse(strict.body());
    EXPECT_EQ(sv["verdict"]["pass"], false);
    ASSERT_EQ(sv["verdict"]["failed"].size(), 1u) << sv.dump();
    EXPECT_EQ(sv["verdict"]["failed"][0]["quantity"], "psnr");
    EXPECT_EQ(sv["verdict"]["failed"][0]["value"], sv["psnr"]) << "the metric a condition names is computed";
    EXPECT_EQ(sv["verdict"]["failed"][0]["min"], 100);
    EXPECT_DOUBLE_EQ(sv["pixels_over_fraction"].get<double>(), double(sv["pixels_over"]) / double(sv["pixels"]));
    Response lenient = compare({{"expected", referencePng}, {"actual", studentPng}, {"pass", {{"psnr", {{"min", 10}}}, {"ssim", {{"min", 0.5}, {"max", 1}}}}}});
    ASSERT_EQ(lenient.result_int(), 200) << lenient.body();
    EXPECT_EQ(json::parse(lenient.body())["verdict"], json::parse(R"({"pass": true, "failed": []})"));
    Response identical = compare({{"expected", referencePng}, {"actual", referencePng}, {"pass", {{"psnr", {{"min", 35}}}}}});
    EXPECT_EQ(json::parse(identical.body())["verdict"]["pass"], true) << "identical images: psnr null, above any min";
    for (auto [pass, pointer] :
         {std::pair{json::parse(R"({"psnr": {}})"), "/pass/psnr"}, std::pair{json::parse(R"({"psnr": {"min": 5, "max": 1}})"), "/pass/psnr/max"},
          std::pair{json::parse(R"({"bogus": {"min": 1}})"), "/pass/bogus"}, std::pair{json::parse(R"({})"), "/pass"},
          std::pair{json::parse(R"({"ssim": {"min": "high"}})"), "/pass/ssim/min"}}) {
        Response bad = compare({{"expected", referencePng}, {"actual", studentPng}, {"pass", pass}});
        ASSERT_EQ(bad.result_int(), 422) << pass.dump() << " " << bad.body();
        EXPECT_EQ(json::parse(bad.body())["pointer"], pointer) << bad.body();
    }
    Response opaque = compare({{"expected", referencePng}, {"actual", studentPng}, {"mask", true}});
    ASSERT_EQ(opaque.result_int(), 422) << opaque.body();
    EXPECT_EQ(json::parse(opaque.body())["pointer"], "/mask");
    EXPECT_NE(json::parse(opaque.body())["detail"].get<std::string>().find("opaque"), std::string::npos) << opaque.body();

    // Sizes must match; a bad PNG and a bad scene are 422 at their pointer.
    Response bigger = post(port, smallScene(40));
    Response mismatch = compare({{"expected", json::parse(reference)}, {"actual", "data:image/png;base64," + trompe::testing::base64(bigger.body())}});
    EXPECT_EQ(mismatch.result_int(), 422);
    EXPECT_EQ(problemOf(mismatch)["pointer"], "/actual");
    Response notPng = compare({{"expected", referencePng}, {"actual", "data:image/png;base64,R0lGODlhAQABAAAAACw="}});
    EXPECT_EQ(notPng.result_int(), 422);
    EXPECT_EQ(problemOf(notPng)["pointer"], "/actual");
    json badScene = json::parse(reference);
    badScene["meshes"]["b"]["radius"] = -1;
    Response invalidScene = compare({{"expected", badScene}, {"actual", referencePng}});
    EXPECT_EQ(invalidScene.result_int(), 422);
    EXPECT_EQ(problemOf(invalidScene)["pointer"], "/expected/meshes/b/radius");
}

TEST_F(ServerIntegrationTest, CompareGradesAClassAgainstOneReferenceWithScoresPerObject) {
    using nlohmann::json;
    unsigned short port = server->port();
    auto compare = [&](const json& body) {
        Client c(port);
        return c.request(http::verb::post, "/v1/compare", body.dump());
    };
    // Two unit spheres side by side, orthographic, 96×48 over 4×2 world units: 24 pixels a unit. The
    // reference is Phong; students render it flat, or with the right sphere's colour wrong.
    json reference = json::parse(R"({"version": 1, "output": {"width": 96, "height": 48},
        "camera": {"type": "orthographic", "eye": [0, 0, 5], "target": [0, 0, 0], "height": 2},
        "materials": {"a": {"diffuse": [0.8, 0.3, 0.2], "specular": [1, 1, 1]}, "b": {"diffuse": [0.2, 0.5, 0.8]}},
        "meshes": {"s": {"primitive": "sphere", "slices": 48, "stacks": 24}},
        "objects": [{"name": "left", "mesh": "s", "material": "a", "transform": {"translate": [-1, 0, 0]}},
                    {"name": "right", "mesh": "s", "material": "b", "transform": {"translate": [1, 0, 0]}}]})");
    json flat = reference, wrongRight = reference;
    flat["shading"] = "flat";
    wrongRight["materials"]["b"]["diffuse"] = {0.8, 0.5, 0.2};
    auto uri = [&](const json& scene) {
        Response r = post(port, scene.dump());
        EXPECT_EQ(r.result_int(), 200) << r.body();
        return "data:image/png;base64," + trompe::testing::base64(r.body());
    };
    std::string exact = uri(reference), flatPng = uri(flat), wrongPng = uri(wrongRight);
    json small = json::parse(smallScene(32));
    std::string smallPng = uri(small);

    // A fresh reference is rendered (X-Cache: miss), then kept by the worker that rendered it.
    reference["extras"] = {{"grading-test", 1}}; // a body no earlier test sent
    json body = {{"expected", reference},
                 {"actual", {exact, {{"id", "flat"}, {"png", flatPng}}, {{"id", "wrong"}, {"png", wrongPng}}, {{"id", "small"}, {"png", smallPng}}}},
                 {"objects", true},
                 {"pass", {{"psnr", {{"min", 40}}}}}};
    Response graded = compare(body);
    ASSERT_EQ(graded.result_int(), 200) << graded.body();
    EXPECT_EQ(graded["X-Cache"], "miss");
    json g = json::parse(graded.body());
    ASSERT_EQ(g["submissions"].size(), 4u);
    const json &first = g["submissions"][0], &flatOne = g["submissions"][1], &wrong = g["submissions"][2], &bad = g["submissions"][3];
    EXPECT_EQ(first["id"], "0") << "an entry without an id is named by its index";
    EXPECT_EQ(first["max_abs"], 0);
    EXPECT_EQ(first["verdict"]["pass"], true);
    EXPECT_EQ(flatOne["verdict"]["pass"], false);
    EXPECT_EQ(flatOne["verdict"]["failed"][0]["quantity"], "psnr");
    EXPECT_EQ(bad["error"]["pointer"], "/actual/3/png");
    EXPECT_NE(bad["error"]["detail"].get<std::string>().find("32×32"), std::string::npos) << bad.dump();
    EXPECT_EQ(bad["verdict"]["pass"], false) << "an unreadable submission fails";
    EXPECT_EQ(g["summary"], json::parse(R"({"submissions": 4, "passed": 1, "failed": 3, "errors": 1})"));
    // Per object: each sphere a disc of radius 24 px (π·24² = 1809.6 pixels at pixel centres, give
    // or take the 48-gon's outline), keyed by name. Only the right one differs in the wrong student.
    for (const char* name : {"left", "right"}) {
        double disc = 3.14159265 * 24 * 24;
        EXPECT_NEAR(first["objects"][name]["pixels"].get<double>(), disc, 0.01 * disc) << name;
        EXPECT_EQ(first["objects"][name]["max_abs"], 0) << name;
        EXPECT_EQ(first["objects"][name]["index"], std::string(name) == "left" ? 0 : 1);
    }
    EXPECT_EQ(wrong["objects"]["left"]["max_abs"], 0);
    EXPECT_GE(wrong["objects"]["right"]["max_abs"].get<int>(), 100) << "0.6 of diffuse red more";
    EXPECT_GT(flatOne["objects"]["left"]["max_abs"].get<int>(), 0);

    // The same reference again: the worker that has it answers from its cache (one of two workers
    // may not have it yet; after a few requests both do), with the same numbers.
    bool hit = false;
    for (int i = 0; i < 6 && !hit; ++i) {
        Response again = compare(body);
        ASSERT_EQ(again.result_int(), 200);
        hit = again["X-Cache"] == "hit";
        if (hit) {
            EXPECT_EQ(again.body(), graded.body());
        }
    }
    EXPECT_TRUE(hit) << "the reference is kept across requests";

    // Conditions per object: the frame may pass while one object fails, and the failure names it.
    Response perObject = compare({{"expected", reference},
                                  {"actual", {exact, wrongPng}},
                                  {"metrics", {"max_abs"}},
                                  {"pass", {{"psnr", {{"min", 10}}}}},
                                  {"object_pass", {{"max_abs", {{"max", 20}}}}}});
    ASSERT_EQ(perObject.result_int(), 200) << perObject.body();
    json po = json::parse(perObject.body());
    EXPECT_EQ(po["submissions"][0]["verdict"], json::parse(R"({"pass": true, "failed": []})")) << "identical: every object passes";
    const json& pv = po["submissions"][1]["verdict"];
    EXPECT_EQ(pv["pass"], false) << pv.dump();
    ASSERT_EQ(pv["failed"].size(), 1u) << pv.dump();
    EXPECT_EQ(pv["failed"][0]["object"], "right");
    EXPECT_EQ(pv["failed"][0]["quantity"], "max_abs");
    EXPECT_EQ(pv["failed"][0]["value"], wrong["objects"]["right"]["max_abs"]);
    EXPECT_TRUE(po["submissions"][1].contains("objects")) << "object_pass computes the scores it checks";
    Response pngObjects = compare({{"expected", exact}, {"actual", exact}, {"object_pass", {{"psnr", {{"min", 30}}}}}});
    EXPECT_EQ(pngObjects.result_int(), 422);
    EXPECT_EQ(problemOf(pngObjects)["pointer"], "/object_pass");
    Response emptyObjectPass = compare({{"expected", reference}, {"actual", exact}, {"object_pass", json::object()}});
    EXPECT_EQ(problemOf(emptyObjectPass)["pointer"], "/object_pass");

    // A mask of one object gives, to the last digit, that object's per-object scores: both read
    // the same pixels, one on the whole frame and one on the object's rectangle.
    Response masked = compare({{"expected", reference}, {"actual", wrongPng}, {"mask", {{"objects", {"right"}}}}});
    ASSERT_EQ(masked.result_int(), 200) << masked.body();
    json m = json::parse(masked.body());
    EXPECT_FALSE(m.contains("submissions")) << "one actual keeps the one-image answer";
    for (const char* metric : {"pixels", "rmse", "psnr", "ssim", "max_abs", "mean_abs", "tolerant_mean_abs", "pixels_over"})
        EXPECT_EQ(m[metric], wrong["objects"]["right"][metric]) << metric;
    Response byIndex = compare({{"expected", reference}, {"actual", wrongPng}, {"mask", {{"objects", {1}}}}});
    EXPECT_EQ(byIndex.body(), masked.body());

    // A mask PNG: white is compared. The left half holds only the left sphere, which is right.
    Image half{96, 48, 3, std::vector<uint8_t>(96 * 48 * 3, 0), 8};
    for (int y = 0; y < 48; ++y)
        for (int x = 0; x < 48; ++x) std::fill_n(half.pixels.begin() + (y * 96 + x) * 3, 3, 255);
    std::string halfPng = "data:image/png;base64," + trompe::testing::base64(encodePng(half, PngCompression::Fast));
    Response left = compare({{"expected", exact}, {"actual", wrongPng}, {"mask", halfPng}, {"metrics", {"max_abs"}}, {"heatmap", true}, {"legend", true}});
    ASSERT_EQ(left.result_int(), 200) << left.body();
    json l = json::parse(left.body());
    EXPECT_EQ(l["pixels"], 48 * 48);
    EXPECT_EQ(l["max_abs"], 0);
    Expected<std::string> heat = decodeDataUri(l["heatmap"].get<std::string>());
    ASSERT_TRUE(heat);
    auto heatImage = decodePng(*heat);
    ASSERT_TRUE(heatImage.has_value());
    EXPECT_EQ(heatImage->at(90, 24)[2], 64) << "dark blue outside the mask";
    EXPECT_EQ(l["legend"]["scale"], 8);
    EXPECT_EQ(l["legend"]["outside_mask"], json({0, 0, 64}));
    Expected<std::string> legendBytes = decodeDataUri(l["legend"]["png"].get<std::string>());
    ASSERT_TRUE(legendBytes);
    auto legend = decodePng(*legendBytes);
    ASSERT_TRUE(legend.has_value());
    // The ramp, 8 pixels a level from x = 6: black at 0, red at 16 levels, yellow past 32.
    EXPECT_EQ(legend->at(6, 2)[0], 0);
    const uint8_t* red = legend->at(6 + 16 * 8, 2);
    EXPECT_EQ(red[0], 255);
    EXPECT_LE(red[1], 8);
    const uint8_t* yellow = legend->at(6 + 33 * 8, 2);
    EXPECT_EQ(yellow[0], 255);
    EXPECT_EQ(yellow[1], 255);

    // Each bad part at its pointer.
    std::vector<std::pair<json, std::string>> bads = {
        {{{"expected", exact}, {"actual", json::array()}}, "/actual"},
        {{{"expected", exact}, {"actual", {{{"id", "a"}, {"png", exact}}, {{"id", "a"}, {"png", exact}}}}}, "/actual/1/id"},
        {{{"expected", exact}, {"actual", {exact, 7}}}, "/actual/1"},
        {{{"expected", exact}, {"actual", {{{"png", "student.png"}}}}}, "/actual/0/png"},
        {{{"expected", exact}, {"actual", exact}, {"objects", true}}, "/objects"},
        {{{"expected", exact}, {"actual", exact}, {"mask", {{"objects", {0}}}}}, "/mask/objects"},
        {{{"expected", reference}, {"actual", exact}, {"mask", {{"objects", {"middle"}}}}}, "/mask/objects/0"},
        {{{"expected", reference}, {"actual", exact}, {"mask", {{"objects", {2}}}}}, "/mask/objects/0"},
        {{{"expected", reference}, {"actual", exact}, {"mask", smallPng}}, "/mask"},
        {{{"expected", reference}, {"actual", exact}, {"mask", "yes"}}, "/mask"},
        {{{"expected", reference}, {"actual", exact}, {"legend", 1}}, "/legend"},
    };
    for (const auto& [request, pointer] : bads) {
        Response r = compare(request);
        EXPECT_EQ(r.result_int(), 422) << pointer << " " << r.body();
        EXPECT_EQ(problemOf(r)["pointer"], pointer) << r.body();
    }
}

TEST_F(ServerIntegrationTest, WorkersAreTheFirstTheKernelStopsOnMemoryExhaustion) {
    // The server's children, by the PPid line of every process's status.
    std::vector<int> pids;
    for (const auto& entry : std::filesystem::directory_iterator("/proc")) {
        std::string name = entry.path().filename();
        if (name.find_first_not_of("0123456789") != std::string::npos) continue;
        std::ifstream status(entry.path() / "status");
        for (std::string line; std::getline(status, line);)
            if (line.rfind("PPid:", 0) == 0 && std::stoi(line.substr(5)) == server->pid()) pids.push_back(std::stoi(name));
    }
    ASSERT_EQ(pids.size(), 2u) << "two workers";
    for (int pid : pids) {
        std::ifstream adj("/proc/" + std::to_string(pid) + "/oom_score_adj");
        int value = 0;
        adj >> value;
        EXPECT_EQ(value, 1000) << "worker " << pid;
    }
    std::ifstream own("/proc/" + std::to_string(server->pid()) + "/oom_score_adj");
    int serverValue = -1;
    own >> serverValue;
    EXPECT_LT(serverValue, 1000) << "the server itself keeps its score";
}

TEST(CliIntegrationTest, CompareScoresLikeTheService) {
    std::string dir = ::testing::TempDir();
    std::string scene = std::string(TROMPE_SOURCE_DIR) + "/examples/phong-sphere.json";
    std::string png = dir + "trompe-cli-compare.png", out = dir + "trompe-cli-compare.json", heat = dir + "trompe-cli-heat.png";
    ASSERT_EQ(std::system((std::string(TROMPE_BINARY) + " render " + scene + " -o " + png).c_str()), 0);
    ASSERT_EQ(
        std::system((std::string(TROMPE_BINARY) + " compare " + scene + " " + png + " --mask --metrics rmse,max_abs --heatmap " + heat + " > " + out).c_str()),
        0);
    auto answer = nlohmann::json::parse(readFile(out));
    EXPECT_EQ(answer["rmse"], 0.0) << "a scene against its own render";
    EXPECT_EQ(answer["max_abs"], 0);
    EXPECT_FALSE(answer.contains("ssim")) << "only the metrics asked for";
    EXPECT_GT(answer["pixels"].get<int>(), 0);
    EXPECT_LT(answer["pixels"].get<int>(), 512 * 512) << "--mask: object pixels only";
    auto heatmap = decodePng(readFile(heat));
    ASSERT_TRUE(heatmap.has_value());
    EXPECT_EQ(heatmap->width, 512);
    // A PNG of another size: the 422 is printed, and the exit status says so.
    std::string small = dir + "trompe-cli-small.png";
    std::ofstream(dir + "trompe-cli-small.json")
        << R"({"version": 1, "output": {"width": 8, "height": 8}, "meshes": {"b": {"primitive": "cube"}}, "objects": [{"mesh": "b"}]})";
    ASSERT_EQ(std::system((std::string(TROMPE_BINARY) + " render " + dir + "trompe-cli-small.json -o " + small).c_str()), 0);
    int status = std::system((std::string(TROMPE_BINARY) + " compare " + scene + " " + small + " 2> " + out).c_str());
    EXPECT_EQ(WEXITSTATUS(status), 1);
    EXPECT_NE(readFile(out).find("/actual: actual: the image is 8×8, expected is 512×512"), std::string::npos) << readFile(out);
}

// OpenImageIO and Assimp (~250 libraries) are opened only by a scene with image textures or mesh
// files; without the module such a scene fails clearly and every other scene renders the same.
TEST(CliIntegrationTest, OpensTheCodecModuleOnlyForMeshFilesAndNeverOpenImageIO) {
    std::string dir = ::testing::TempDir(), examples = std::string(TROMPE_SOURCE_DIR) + "/examples/";
    // A PNG texture on a cube: read by libspng in the binary, no module.
    trompe::Image texels;
    texels.width = 2, texels.height = 2, texels.channels = 4;
    texels.pixels = {255, 0, 0, 255, 0, 255, 0, 255, 0, 0, 255, 255, 255, 255, 255, 255};
    std::ofstream(dir + "trompe-codecs-image.json")
        << R"({"version": 1, "output": {"width": 64, "height": 64}, "textures": {"t": {"source": {"image": "data:image/png;base64,)" +
               trompe::testing::base64(encodePng(texels, PngCompression::Fast)) +
               R"("}, "filter": "nearest"}}, "materials": {"m": {"texture": "t"}}, "meshes": {"c": {"primitive": "cube"}}, "objects": [{"mesh": "c", "material": "m"}]})";
    auto run = [&](const std::string& environment, const std::string& scene, const std::string& png) {
        std::string log = dir + "trompe-cli-codecs.log";
        int status = std::system((environment + " " + TROMPE_BINARY + " render " + scene + " -o " + png + " 2> " + log).c_str());
        return std::pair{WEXITSTATUS(status), readFile(log)};
    };
    auto [plainStatus, plainLog] = run("LD_DEBUG=libs", examples + "phong-sphere.json", dir + "trompe-codecs-a.png");
    ASSERT_EQ(plainStatus, 0) << plainLog;
    EXPECT_EQ(plainLog.find("libassimp"), std::string::npos) << "a scene without mesh files never loads Assimp";
    auto [imageStatus, imageLog] = run("LD_DEBUG=libs", dir + "trompe-codecs-image.json", dir + "trompe-codecs-e.png");
    ASSERT_EQ(imageStatus, 0) << imageLog;
    EXPECT_EQ(imageLog.find("libtrompe-codecs"), std::string::npos) << "images need no module";
    EXPECT_NE(imageLog.find("libspng"), std::string::npos) << "the check above can fail: LD_DEBUG lists the libraries";
    auto [texturedStatus, texturedLog] = run("LD_DEBUG=libs", examples + "mesh-textures.json", dir + "trompe-codecs-b.png");
    ASSERT_EQ(texturedStatus, 0);
    EXPECT_NE(texturedLog.find("libassimp"), std::string::npos) << "the checks above can fail";
    for (const std::string* log : {&plainLog, &imageLog, &texturedLog})
        EXPECT_EQ(log->find("libOpenImageIO"), std::string::npos) << "the product never loads OpenImageIO";

    auto [withoutStatus, withoutLog] = run("TROMPE_CODECS=/nonexistent/libtrompe-codecs.so", examples + "phong-sphere.json", dir + "trompe-codecs-c.png");
    EXPECT_EQ(withoutStatus, 0) << withoutLog;
    EXPECT_EQ(readFile(dir + "trompe-codecs-c.png"), readFile(dir + "trompe-codecs-a.png"));
    auto [imageWithout, imageWithoutLog] = run("TROMPE_CODECS=/nonexistent/libtrompe-codecs.so", dir + "trompe-codecs-image.json", dir + "trompe-codecs-f.png");
    EXPECT_EQ(imageWithout, 0) << imageWithoutLog;
    EXPECT_EQ(readFile(dir + "trompe-codecs-f.png"), readFile(dir + "trompe-codecs-e.png"));
    auto [missingStatus, missingLog] = run("TROMPE_CODECS=/nonexistent/libtrompe-codecs.so", examples + "mesh-textures.json", dir + "trompe-codecs-d.png");
    EXPECT_NE(missingStatus, 0);
    EXPECT_NE(missingLog.find("the codec module libtrompe-codecs.so (Assimp) could not be opened"), std::string::npos) << missingLog;
}

TEST(CliIntegrationTest, ManyScenesRenderInOneContextAsEachAlone) {
    namespace fs = std::filesystem;
    std::string dir = ::testing::TempDir() + "trompe-cli-batch/";
    fs::remove_all(dir);
    fs::create_directories(dir);
    std::string examples = std::string(TROMPE_SOURCE_DIR) + "/examples/";
    std::ofstream(dir + "bad.json") << R"({"version": 1, "meshes": {"b": {"primitive": "sphere", "radius": -1}}, "objects": [{"mesh": "b"}]})";
    // Texture, toon outline and plain scenes in turn, with a bad one between: no state may carry over.
    std::vector<std::string> names = {"texture-mapping", "toon", "phong-sphere", "mesh-textures", "house"};
    std::string command = std::string(TROMPE_BINARY) + " render";
    for (size_t k = 0; k < names.size(); ++k) {
        command += " " + examples + names[k] + ".json";
        if (k == 2) command += " " + dir + "bad.json";
    }
    int status = std::system((command + " -o " + dir + "out 2> " + dir + "err.txt").c_str());
    EXPECT_EQ(WEXITSTATUS(status), 1) << "a scene failed";
    std::string err = readFile(dir + "err.txt");
    EXPECT_NE(err.find(dir + "bad.json:   /meshes/b/radius: "), std::string::npos) << err;
    EXPECT_FALSE(fs::exists(dir + "out/bad.png"));
    for (const std::string& name : names) {
        std::string alone = dir + name + ".alone.png";
        ASSERT_EQ(std::system((std::string(TROMPE_BINARY) + " render " + examples + name + ".json -o " + alone).c_str()), 0);
        EXPECT_EQ(readFile(dir + "out/" + name + ".png"), readFile(alone)) << name << ": the same bytes as rendered alone";
    }
    // Two scenes that would overwrite each other are refused before anything renders.
    std::string twice = std::string(TROMPE_BINARY) + " render " + examples + "house.json " + dir + "../house.json -o " + dir + "twice 2> /dev/null";
    EXPECT_EQ(WEXITSTATUS(std::system(twice.c_str())), 2);
    EXPECT_FALSE(fs::exists(dir + "twice"));
}

// Format 1.2's 16-bit colour and uv buffer from the command line: the files are 16-bit PNGs, the
// colour the same samples as the service's in-process renderer gives.
TEST(CliIntegrationTest, SixteenBitColourAndTheUvBufferAreWrittenAsSixteenBitPngs) {
    namespace fs = std::filesystem;
    std::string dir = ::testing::TempDir() + "trompe-cli-deep/";
    fs::remove_all(dir);
    fs::create_directories(dir);
    auto j = nlohmann::json::parse(readFile(std::string(TROMPE_SOURCE_DIR) + "/examples/texture-mapping.json"));
    j["version"] = 1.2;
    j["output"]["bit_depth"] = 16;
    j["output"]["color_space"] = "srgb";
    std::ofstream(dir + "deep.json") << j.dump();
    j["output"]["buffers"] = {"color", "uv"};
    std::ofstream(dir + "buffers.json") << j.dump();
    const std::string render = std::string(TROMPE_BINARY) + " render ";
    ASSERT_EQ(std::system((render + dir + "deep.json -o " + dir + "deep.png").c_str()), 0);
    ASSERT_EQ(std::system((render + dir + "buffers.json -o " + dir + "out/").c_str()), 0);
    auto deep = decodePng(readFile(dir + "deep.png"), true);
    ASSERT_TRUE(deep);
    EXPECT_EQ(deep->bitDepth, 16);
    for (const char* name : {"buffers.default.color.png", "buffers.default.uv.png"}) {
        auto image = decodePng(readFile(dir + "out/" + name), true);
        ASSERT_TRUE(image) << name;
        EXPECT_EQ(image->bitDepth, 16) << name;
    }
    EXPECT_EQ(decodePng(readFile(dir + "out/buffers.default.color.png"), true)->pixels, deep->pixels);
}

// An Indexed Job's pods split a folder with no coordinator: COUNT processes given the same list,
// in any order, render every scene exactly once.
TEST(CliIntegrationTest, ShardsRenderEverySceneExactlyOnce) {
    namespace fs = std::filesystem;
    std::string dir = ::testing::TempDir() + "trompe-cli-shards/";
    fs::remove_all(dir);
    fs::create_directories(dir + "scenes");
    std::vector<std::string> scenes;
    for (int k = 0; k < 7; ++k) {
        scenes.push_back(dir + "scenes/s" + std::to_string(k) + ".json");
        std::ofstream(scenes.back()) << smallScene(8 + k);
    }
    std::map<std::string, int> renderedBy;
    for (int shard = 0; shard < 3; ++shard) {
        std::string command = std::string(TROMPE_BINARY) + " render";
        for (size_t k = 0; k < scenes.size(); ++k) command += " " + scenes[(k * 5 + size_t(shard)) % scenes.size()]; // another order each time
        std::string out = dir + "out" + std::to_string(shard);
        // Shard 2 takes its index from the Indexed Job's variable.
        std::string shardFlag = shard == 2 ? " --shard 3" : " --shard " + std::to_string(shard) + "/3";
        std::string env = shard == 2 ? "JOB_COMPLETION_INDEX=2 " : "";
        ASSERT_EQ(std::system((env + command + shardFlag + " -o " + out + " 2> /dev/null").c_str()), 0) << shard;
        for (auto& entry : fs::directory_iterator(out)) renderedBy[entry.path().filename().string()]++;
    }
    ASSERT_EQ(renderedBy.size(), scenes.size()) << "every scene";
    for (auto& [name, times] : renderedBy) EXPECT_EQ(times, 1) << name << " exactly once";
    // A bad shard is refused before anything renders.
    EXPECT_EQ(WEXITSTATUS(std::system((std::string(TROMPE_BINARY) + " render " + scenes[0] + " --shard 3/3 -o " + dir + "bad 2> /dev/null").c_str())), 2);
    EXPECT_EQ(WEXITSTATUS(std::system((std::string(TROMPE_BINARY) + " render " + scenes[0] + " --shard 3 -o " + dir + "bad 2> /dev/null").c_str())), 2)
        << "COUNT alone needs JOB_COMPLETION_INDEX";
}

// --log-format json: one JSON object per line, with a timestamp and a level, the request's id,
// status, stage timings and worker, and the W3C trace id of a client's traceparent.
TEST(ServerLogIntegrationTest, JsonLogLinesCarryTheRequestAndItsTrace) {
    std::string log = ::testing::TempDir() + "trompe-json-log.txt";
    {
        Server s({"--workers", "1", "--log-format", "json"}, {.stderrPath = log});
        Response ok =
            post(s.port(), smallScene(16), {{"X-Request-Id", "req-json-1"}, {"traceparent", "00-4bf92f3577b34da6a3ce929d0e0e4736-00f067aa0ba902b7-01"}});
        ASSERT_EQ(ok.result_int(), 200);
        Response bad =
            post(s.port(), "{\"version\": 1}", {{"X-Request-Id", "req-json-2"}, {"traceparent", "00-00000000000000000000000000000000-00f067aa0ba902b7-01"}});
        ASSERT_EQ(bad.result_int(), 422);
    }
    std::ifstream in(log);
    std::string line;
    int lines = 0;
    bool sawRender = false, sawProblem = false;
    while (std::getline(in, line)) {
        ++lines;
        nlohmann::json j = nlohmann::json::parse(line, nullptr, false);
        ASSERT_FALSE(j.is_discarded()) << "not JSON: " << line;
        ASSERT_TRUE(j.contains("time") && j.contains("level")) << line;
        EXPECT_EQ(j["time"].get<std::string>().size(), 24u) << "2026-12-16T15:31:43.123Z";
        if (j.value("request_id", "") == "req-json-1") {
            sawRender = true;
            EXPECT_EQ(j["status"], 200);
            EXPECT_EQ(j["method"], "POST");
            EXPECT_EQ(j["path"], "/v1/render");
            EXPECT_EQ(j["level"], "info");
            EXPECT_EQ(j["trace_id"], "4bf92f3577b34da6a3ce929d0e0e4736");
            EXPECT_GT(j["worker_pid"].get<int>(), 0);
            EXPECT_TRUE(j["stages_ms"].contains("draw")) << line;
        }
        if (j.value("request_id", "") == "req-json-2") {
            sawProblem = true;
            EXPECT_EQ(j["status"], 422);
            EXPECT_EQ(j["level"], "warn");
            EXPECT_FALSE(j.contains("trace_id")) << "an all-zero trace id is invalid";
        }
    }
    EXPECT_TRUE(sawRender);
    EXPECT_TRUE(sawProblem);
    EXPECT_GE(lines, 4) << "start-up lines too, the worker's included";
}

// The response cache: a repeat is answered without a worker, by the exact body or by the same
// scene spelled otherwise; a changed scene never is; the PNG stays at its Content-Location.
TEST(ResponseCacheIntegrationTest, ARepeatIsAnsweredWithoutAWorkerAndAChangeNeverIs) {
    Server s({"--workers", "1", "--deadline-ms", "1200"});
    std::string scene = smallScene(48);
    Response first = post(s.port(), scene);
    ASSERT_EQ(first.result_int(), 200) << first.body();
    EXPECT_EQ(first["X-Cache"], "miss");
    // The only worker hangs: what is answered now comes from the cache.
    auto hung = std::async(std::launch::async, [&] { return post(s.port(), smallScene(8), {{"X-Trompe-Test", "hang"}}).result_int(); });
    s.waitForInFlight(1);
    Response again = post(s.port(), scene);
    ASSERT_EQ(again.result_int(), 200) << again.body();
    EXPECT_EQ(again["X-Cache"], "hit");
    EXPECT_EQ(again.body(), first.body());
    EXPECT_EQ(again[http::field::etag], first[http::field::etag]);
    EXPECT_EQ(again[http::field::content_location], first[http::field::content_location]);
    // Other key order and a default written out: the same scene, a hit too.
    nlohmann::json reordered = nlohmann::json::parse(scene);
    reordered["output"]["samples"] = 1;
    Response respelled = post(s.port(), reordered.dump(4));
    EXPECT_EQ(respelled["X-Cache"], "hit");
    EXPECT_EQ(respelled.body(), first.body());
    // The JSON representation of a cached render: its own ETag, the PNG linked.
    Response json = post(s.port(), scene, {{"Accept", "application/json"}});
    EXPECT_EQ(json["X-Cache"], "hit");
    EXPECT_NE(json[http::field::etag], first[http::field::etag]);
    EXPECT_EQ(nlohmann::json::parse(json.body())["png"], "data:image/png;base64," + base64Encode(first.body()));
    EXPECT_NE(json[http::field::link].find(std::string(first[http::field::content_location])), std::string::npos);
    EXPECT_EQ(hung.get(), 504);
    // One value changed: rendered anew, a different image.
    nlohmann::json changed = nlohmann::json::parse(scene);
    changed["materials"]["m"]["diffuse"][0] = 0.9;
    Response other = post(s.port(), changed.dump());
    ASSERT_EQ(other.result_int(), 200) << other.body();
    EXPECT_EQ(other["X-Cache"], "miss");
    EXPECT_NE(other.body(), first.body());
    EXPECT_NE(other[http::field::etag], first[http::field::etag]);
    EXPECT_EQ(metric(s.port(), "trompe_response_cache_hits_total"), 3);
    EXPECT_EQ(metric(s.port(), "trompe_response_cache_entries"), 2);
}

TEST(ResponseCacheIntegrationTest, ContentLocationServesThePngWithConditionalRequests) {
    Server s({"--workers", "1"});
    std::string scene = smallScene(40);
    Response r = post(s.port(), scene);
    ASSERT_EQ(r.result_int(), 200);
    std::string location(r[http::field::content_location]), etag(r[http::field::etag]);
    ASSERT_EQ(location, "/v1/renders/" + etag.substr(1, 32) + ".png");
    Client c(s.port());
    Response got = c.request(http::verb::get, location);
    EXPECT_EQ(got.result_int(), 200);
    EXPECT_EQ(got.body(), r.body());
    EXPECT_EQ(got[http::field::etag], etag);
    EXPECT_EQ(got[http::field::content_type], "image/png");
    EXPECT_EQ(got[http::field::cache_control], "public, max-age=31536000, immutable");
    Response notModified = c.request(http::verb::get, location, "", {{"If-None-Match", "\"0000\", W/" + etag}});
    EXPECT_EQ(notModified.result_int(), 304);
    EXPECT_EQ(notModified[http::field::etag], etag);
    EXPECT_TRUE(notModified.body().empty());
    EXPECT_EQ(c.request(http::verb::get, location, "", {{"If-None-Match", "\"0000\""}}).result_int(), 200);
    // A POST the client already has the answer to: 412 (RFC 9110 §13.1.2), whether the scene is
    // cached or only known by its ETag.
    Response precondition = post(s.port(), scene, {{"If-None-Match", etag}});
    EXPECT_EQ(precondition.result_int(), 412) << precondition.body();
    EXPECT_EQ(precondition[http::field::etag], etag);
    EXPECT_EQ(post(s.port(), scene, {{"If-None-Match", "\"other\""}}).result_int(), 200);
    // Unknown and malformed addresses: 404 saying what to do; other methods: 405.
    Response missing = c.request(http::verb::get, "/v1/renders/0123456789abcdef0123456789abcdef.png");
    EXPECT_EQ(missing.result_int(), 404);
    EXPECT_NE(problemOf(missing)["detail"].get<std::string>().find("POST its scene to /v1/render again"), std::string::npos);
    EXPECT_EQ(c.request(http::verb::get, "/v1/renders/../../etc/passwd").result_int(), 404);
    EXPECT_EQ(c.request(http::verb::delete_, location).result_int(), 405);
}

TEST(ResponseCacheIntegrationTest, PastItsBudgetTheOldestIsEvictedAndIsThenA404) {
    // The budget fits one of these renders, not two: measured on a server with room for both.
    size_t one = 0;
    {
        Server probe({"--workers", "1"});
        ASSERT_EQ(post(probe.port(), smallScene(64)).result_int(), 200);
        one = size_t(metric(probe.port(), "trompe_response_cache_bytes"));
        ASSERT_GT(one, 0u);
    }
    Server s({"--workers", "1", "--response-cache", std::to_string(one * 3 / 2)});
    Response a = post(s.port(), smallScene(64));
    Response b = post(s.port(), smallScene(65));
    ASSERT_EQ(a.result_int(), 200);
    ASSERT_EQ(b.result_int(), 200);
    Client c(s.port());
    EXPECT_EQ(c.request(http::verb::get, std::string(a[http::field::content_location])).result_int(), 404) << "evicted";
    EXPECT_EQ(c.request(http::verb::get, std::string(b[http::field::content_location])).result_int(), 200);
    EXPECT_EQ(metric(s.port(), "trompe_response_cache_evictions_total"), 1);
    EXPECT_LE(metric(s.port(), "trompe_response_cache_bytes"), double(one * 3 / 2));
    Response again = post(s.port(), smallScene(64));
    EXPECT_EQ(again["X-Cache"], "miss");
    EXPECT_EQ(again.body(), a.body()) << "re-rendered: the same bytes";
}

// The workers' mesh and texture caches, seen from /metrics: a second render of the same textured
// mesh (another camera, so no response-cache hit) finds both; --render-cache 0 keeps nothing. The
// framebuffers are kept either way (a frame of the same size: a hit).
TEST(RenderCacheIntegrationTest, WorkersReportTheirMeshAndTextureCachesInMetrics) {
    std::string scene = readFile(std::string(TROMPE_SOURCE_DIR) + "/examples/texture-mapping.json");
    // The sum of a series over its labelled lines that contain `having` (and not `without`).
    auto counter = [](unsigned short port, const std::string& series, const std::string& having = "", const std::string& without = "") {
        std::string body = Client(port).request(http::verb::get, "/metrics").body();
        double sum = 0;
        for (size_t at = body.find("\n" + series + "{"); at != std::string::npos; at = body.find("\n" + series + "{", at + 1)) {
            std::string labels = body.substr(at, body.find("} ", at) - at);
            if (labels.find(having) == std::string::npos || (!without.empty() && labels.find(without) != std::string::npos)) continue;
            sum += std::stod(body.substr(body.find("} ", at) + 2));
        }
        return sum;
    };
    const std::string framebuffer = "kind=\"framebuffer\"";
    for (bool cached : {true, false}) {
        std::vector<std::string> flags = {"--workers", "1", "--response-cache", "0"};
        if (!cached) flags.insert(flags.end(), {"--render-cache", "0"});
        Server s(flags);
        nlohmann::json moved = nlohmann::json::parse(scene);
        ASSERT_EQ(post(s.port(), scene).result_int(), 200);
        const double framebufferHits = counter(s.port(), "trompe_worker_render_cache_hits_total", framebuffer);
        moved["camera"]["eye"] = {0.5, 2.5, 6};
        ASSERT_EQ(post(s.port(), moved.dump()).result_int(), 200);
        double hits = counter(s.port(), "trompe_worker_render_cache_hits_total", "", framebuffer);
        double bytes = counter(s.port(), "trompe_worker_render_cache_bytes");
        if (cached) {
            EXPECT_GE(hits, 2) << "the second render found its meshes and textures";
            EXPECT_GT(bytes, 0);
            EXPECT_GT(counter(s.port(), "trompe_worker_render_cache_budget_bytes"), 0);
        } else {
            EXPECT_EQ(hits, 0);
            EXPECT_EQ(bytes, 0);
        }
        EXPECT_EQ(counter(s.port(), "trompe_worker_render_cache_hits_total", framebuffer), framebufferHits + 1) << "the same size: its framebuffer";
        EXPECT_GT(counter(s.port(), "trompe_worker_framebuffer_bytes"), 0);
        EXPECT_GT(counter(s.port(), "trompe_worker_framebuffer_budget_bytes"), 0);
    }
}

// The CLI's edges a shell script meets: --version, -o - (standard output), -o DIR/ with one scene,
// and arguments that are refused instead of being taken for something else.
TEST(CliIntegrationTest, StandardOutputFoldersVersionAndBadArguments) {
    namespace fs = std::filesystem;
    std::string dir = ::testing::TempDir() + "trompe-cli-edges/";
    fs::remove_all(dir);
    fs::create_directories(dir);
    std::string bin = TROMPE_BINARY, scene = std::string(TROMPE_SOURCE_DIR) + "/examples/toon.json";
    auto run = [&](const std::string& args, const std::string& out) {
        return WEXITSTATUS(std::system((bin + " " + args + " > " + out + " 2> " + dir + "stderr").c_str()));
    };
    ASSERT_EQ(run("--version", dir + "version"), 0);
    EXPECT_EQ(readFile(dir + "version").rfind("trompe " TROMPE_VERSION, 0), 0u) << readFile(dir + "version");
    EXPECT_NE(readFile(dir + "version").find("\nGL_RENDERER llvmpipe"), std::string::npos) << readFile(dir + "version");
    EXPECT_NE(readFile(dir + "version").find("\nGL_VERSION 4.5 (Core Profile) Mesa "), std::string::npos) << "the Mesa version";
    EXPECT_EQ(run("", "/dev/null"), 2) << "no command";
    EXPECT_EQ(run("render " + scene + " -o " + dir + "x.png --bogus", "/dev/null"), 2);
    EXPECT_NE(readFile(dir + "stderr").find("--bogus"), std::string::npos) << readFile(dir + "stderr");
    // A flag given twice takes its last value (scripts/serve.sh puts its defaults before "$@").
    ASSERT_EQ(run("render " + scene + " -o " + dir + "first.png -o " + dir + "last.png", "/dev/null"), 0) << readFile(dir + "stderr");
    EXPECT_TRUE(fs::exists(dir + "last.png"));
    EXPECT_FALSE(fs::exists(dir + "first.png"));
    EXPECT_EQ(run("serve --port 8080 --port 70000", "/dev/null"), 2) << "the last --port is the one checked";
    EXPECT_NE(readFile(dir + "stderr").find("70000"), std::string::npos) << readFile(dir + "stderr");
    EXPECT_EQ(run("serve --port 70000", "/dev/null"), 2);
    EXPECT_NE(readFile(dir + "stderr").find("--port"), std::string::npos) << readFile(dir + "stderr");
    EXPECT_EQ(run("serve --max-scene-memory lots", "/dev/null"), 2);
    EXPECT_NE(readFile(dir + "stderr").find("not a size in bytes"), std::string::npos) << readFile(dir + "stderr");
    ASSERT_EQ(run("render " + scene + " -o " + dir + "file.png", "/dev/null"), 0);
    EXPECT_EQ(readFile(dir + "stderr"), "render: 1 rendered, 0 failed\n") << "the summary line, and no progress off a terminal";
    ASSERT_EQ(run("render " + scene + " -o -", dir + "stdout.png"), 0);
    EXPECT_EQ(readFile(dir + "stdout.png"), readFile(dir + "file.png")) << "-o - writes the PNG itself to standard output";
    EXPECT_FALSE(fs::exists(dir + "-"));
    ASSERT_EQ(run("render " + scene + " -o " + dir + "out/", "/dev/null"), 0) << readFile(dir + "stderr");
    EXPECT_EQ(readFile(dir + "out/toon.png"), readFile(dir + "file.png")) << "one scene into a folder: DIR/<name>.png";
    EXPECT_EQ(run("render " + scene + " " + scene + " -o -", "/dev/null"), 2);
    EXPECT_EQ(run("compare " + scene + " " + dir + "file.png --threshold abc", "/dev/null"), 2);
    EXPECT_NE(readFile(dir + "stderr").find("--threshold takes a number"), std::string::npos);
    EXPECT_EQ(run("compare " + scene + " " + dir + "file.png --heatmap -", "/dev/null"), 2);
    ASSERT_EQ(run("compare " + scene + " " + dir + "file.png --threshold 0.02", dir + "scores.json"), 0);
    EXPECT_EQ(nlohmann::json::parse(readFile(dir + "scores.json"))["max_abs"], 0);
    // A class from the command line: each ACTUAL named by its file, heatmaps into a folder, and a
    // failed verdict is exit status 3. A render of another scene (another size) is that one's error.
    std::string house = std::string(TROMPE_SOURCE_DIR) + "/examples/house.json";
    ASSERT_EQ(run("render " + house + " -o " + dir + "house.png", "/dev/null"), 0);
    // (a repeatable option takes one value: the ACTUAL after it is an ACTUAL, not a second condition)
    EXPECT_EQ(run("compare " + scene + " " + dir + "file.png --pass 'psnr>=30' " + dir + "house.png --objects --heatmap " + dir + "heat/ --metrics psnr",
                  dir + "class.json"),
              3);
    nlohmann::json c = nlohmann::json::parse(readFile(dir + "class.json"));
    EXPECT_EQ(c["summary"], nlohmann::json::parse(R"({"submissions": 2, "errors": 1, "passed": 1, "failed": 1})")) << c.dump();
    EXPECT_EQ(c["submissions"][0]["id"], "file");
    EXPECT_EQ(c["submissions"][1]["error"]["pointer"], "/actual/1/png");
    EXPECT_TRUE(fs::exists(dir + "heat/file.png"));
    EXPECT_EQ(run("compare " + scene + " " + dir + "file.png --mask-objects 0 --metrics max_abs", dir + "one.json"), 0) << readFile(dir + "stderr");
    EXPECT_GT(nlohmann::json::parse(readFile(dir + "one.json"))["pixels"].get<int>(), 0);
    EXPECT_EQ(run("compare " + scene + " " + dir + "file.png --mask --mask-objects 0", "/dev/null"), 2) << "one mask at a time";
    EXPECT_EQ(run("compare " + scene + " " + dir + "file.png --pass 'psnr>>3'", "/dev/null"), 2);

    // validate --format json: one line per file, the service's problem+json with the file added.
    {
        std::ofstream bad(dir + "bad.json");
        bad << R"({"version": 1, "meshes": {"b": {"primitive": "sphere", "radius": -1}}, "objects": [{"mesh": "nothing"}]})";
        std::ofstream broken(dir + "broken.json");
        broken << R"({"version": 1,)";
    }
    ASSERT_EQ(run("validate " + scene + " " + dir + "bad.json " + dir + "broken.json --format json", dir + "validate.jsonl"), 1);
    std::istringstream lines(readFile(dir + "validate.jsonl"));
    std::string line;
    std::vector<nlohmann::json> answers;
    while (std::getline(lines, line)) answers.push_back(nlohmann::json::parse(line));
    ASSERT_EQ(answers.size(), 3u);
    EXPECT_EQ(answers[0], (nlohmann::json{{"file", scene}, {"valid", true}}));
    EXPECT_EQ(answers[1]["status"], 422);
    EXPECT_EQ(answers[1]["type"], "urn:trompe:problem:invalid-scene");
    EXPECT_EQ(answers[1]["pointer"], "/meshes/b/radius");
    EXPECT_EQ(answers[1]["errors"].size(), 2u);
    EXPECT_EQ(answers[1]["file"], dir + "bad.json");
    EXPECT_EQ(answers[2]["status"], 400);
    EXPECT_TRUE(answers[2].contains("offset"));
    EXPECT_EQ(run("validate " + scene + " --format yaml", "/dev/null"), 2);
    EXPECT_EQ(run("validate " + scene, dir + "validate.txt"), 0);
    EXPECT_EQ(readFile(dir + "validate.txt"), "valid\n");
}
