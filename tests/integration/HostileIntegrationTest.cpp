// What an attacker sends a real build/trompe serve, one regression test per way it used to end
// the server, a worker, or the service (the hardening issue's list): invalid UTF-8 everywhere,
// oversized trailers, smuggling shapes, slow clients, costly scenes, exhausted file descriptors,
// workers that cannot start, and signals. Every test also checks that the next request is served.
#include "assets/Base64.h"
#include "assets/MeshImport.h"
#include "server/Router.h"
#include "support/ServerProcess.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <functional>
#include <future>
#include <sstream>
#include <sys/resource.h>
#include <unistd.h>

using namespace trompe;
using namespace trompe::test;

namespace {

std::string postBytes(const std::string& path, const std::string& body, const std::string& extraHeaders = "") {
    return "POST " + path + " HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\nConnection: close\r\nContent-Length: " + std::to_string(body.size()) +
           "\r\n" + extraHeaders + "\r\n" + body;
}

// The body of a raw answer, parsed; also checks that it is valid JSON (and so valid UTF-8).
nlohmann::json jsonBodyOf(const std::string& answer) {
    size_t at = answer.find("\r\n\r\n");
    if (at == std::string::npos) return nullptr;
    return nlohmann::json::parse(answer.substr(at + 4), nullptr, false);
}

void expectServed(const Server& server) {
    ASSERT_TRUE(alive(server.pid())) << "the server process ended";
    Response r = post(server.port(), smallScene(8));
    EXPECT_EQ(r.result_int(), 200) << "the next request is served: " << r.body();
}

class HostileIntegrationTest : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        server = std::make_unique<Server>(std::vector<std::string>{"--workers", "2", "--max-body", "4000000", "--max-scene-memory", "256MiB"});
    }
    static void TearDownTestSuite() { server.reset(); }
    static std::unique_ptr<Server> server;
};
std::unique_ptr<Server> HostileIntegrationTest::server;

} // namespace

TEST_F(HostileIntegrationTest, InvalidUtf8InARequestPathIs404NotAnExit) {
    std::string answer = exchange(server->port(), "GET /nope\xff HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n");
    EXPECT_EQ(statusOf(answer), 404) << answer;
    auto body = jsonBodyOf(answer);
    ASSERT_FALSE(body.is_discarded()) << "the problem is valid JSON: " << answer;
    EXPECT_NE(body["detail"].get<std::string>().find("/nope\xEF\xBF\xBD"), std::string::npos) << "the byte is quoted as U+FFFD";
    answer = exchange(server->port(), "DELETE /v1/render\xc3 HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n");
    EXPECT_EQ(statusOf(answer), 404);
    expectServed(*server);
}

// `curl -X POST .../v1/render` with no -d: Content-Length 0, or no length at all (an empty body by
// RFC 9112), was read on until the 30 s body deadline and answered 408. The answer is an immediate
// 400 naming the empty body; `exchange` gives up after 5 s, far inside the server's deadline.
TEST_F(HostileIntegrationTest, AnEmptyBodyIs400AtOnceNotA408AfterTheBodyDeadline) {
    const std::string head = "Host: x\r\nContent-Type: application/json\r\nConnection: close\r\n";
    for (const char* path : {"/v1/render", "/v1/compare"})
        for (const std::string& length : {std::string("Content-Length: 0\r\n"), std::string()}) {
            std::string answer = exchange(server->port(), "POST " + std::string(path) + " HTTP/1.1\r\n" + head + length + "\r\n", std::chrono::seconds(5));
            ASSERT_EQ(statusOf(answer), 400) << path << " with " << (length.empty() ? "no length" : length) << ": " << answer;
            auto body = jsonBodyOf(answer);
            ASSERT_FALSE(body.is_discarded()) << answer;
            EXPECT_NE(body.dump().find("the body is empty"), std::string::npos) << answer;
        }
    // Keep-alive: the empty request's answer leaves the connection ready for the next request.
    std::string two = "POST /v1/render HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\nContent-Length: 0\r\n\r\n" +
                      postBytes("/v1/render", smallScene(8), "Accept: application/json\r\n");
    std::string answers = exchange(server->port(), two, std::chrono::seconds(5));
    EXPECT_EQ(statusOf(answers), 400) << answers;
    EXPECT_NE(answers.find("HTTP/1.1 200"), std::string::npos) << "the second request on the connection is served: " << answers;
    expectServed(*server);
}

TEST_F(HostileIntegrationTest, InvalidUtf8InAJsonBodyIs400FromTheServerAndFromAWorker) {
    // Small: parsed on the server's thread. Over 64 KiB: parsed by a worker, whose answer carries it.
    std::string small = "{\"version\":1,\"extras\":\"\xff\",\"meshes\":{},\"objects\":[]}";
    std::string large = "{\"version\":1,\"extras\":[\"" + std::string(70000, 'a') + "\",\"\xfe\"],\"meshes\":{},\"objects\":[]}";
    double started = metric(server->port(), "trompe_workers_started_total");
    for (const std::string* body : {&small, &large}) {
        std::string answer = exchange(server->port(), postBytes("/v1/render", *body));
        EXPECT_EQ(statusOf(answer), 400) << answer.substr(0, 300);
        auto problem = jsonBodyOf(answer);
        ASSERT_FALSE(problem.is_discarded());
        EXPECT_EQ(problem["type"], "urn:trompe:problem:invalid-json");
        EXPECT_TRUE(problem.contains("offset"));
    }
    EXPECT_EQ(metric(server->port(), "trompe_workers_started_total"), started) << "no worker ended over it";
    expectServed(*server);
}

TEST_F(HostileIntegrationTest, InvalidUtf8InACompareBodyIs400) {
    std::string body = "{\"expected\":\"data:image/png;base64,\xff\",\"actual\":\"x\"}";
    std::string answer = exchange(server->port(), postBytes("/v1/compare", body));
    EXPECT_EQ(statusOf(answer), 400) << answer;
    EXPECT_FALSE(jsonBodyOf(answer).is_discarded());
    expectServed(*server);
}

TEST_F(HostileIntegrationTest, AMeshFileProblemQuotingARawByteIs422AsTheCliSaysNotA500) {
    std::string ply = "ply\nformat ascii 1.0\nelement vertex 3\np\xffroperty float x\nend_header\n";
    std::string scene =
        R"({"version":1,"meshes":{"m":{"format":"ply","data":"data:application/octet-stream;base64,)" + base64Encode(ply) + R"("}},"objects":[{"mesh":"m"}]})";
    double started = metric(server->port(), "trompe_workers_started_total");
    Response r = post(server->port(), scene);
    EXPECT_EQ(r.result_int(), 422) << r.body();
    auto problem = nlohmann::json::parse(r.body(), nullptr, false);
    ASSERT_FALSE(problem.is_discarded());
    EXPECT_EQ(problem["pointer"], "/meshes/m/data");
    EXPECT_EQ(metric(server->port(), "trompe_workers_started_total"), started) << "the worker that read it is still the same";
    expectServed(*server);
}

// Found by the soak once it counted a worker that a mutated scene ends as a finding: a 12-byte MTL
// (`map_Kd` before any `newmtl`) made Assimp dereference null, and the worker died by SIGSEGV (a
// 500, a respawn, its warm context lost). Assimp now runs in a child of the worker.
TEST_F(HostileIntegrationTest, AMeshFileThatCrashesTheImporterIs422AndTheWorkerLives) {
    nlohmann::json scene = {
        {"version", 1},
        {"meshes", {{"m", {{"format", "obj"}, {"data", "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"}, {"files", {{"m.mtl", "map_Kd t.png"}}}}}}},
        {"objects", {{{"mesh", "m"}}}}};
    double started = metric(server->port(), "trompe_workers_started_total");
    Response r = post(server->port(), scene.dump());
    EXPECT_EQ(r.result_int(), 422) << r.body();
    auto problem = nlohmann::json::parse(r.body(), nullptr, false);
    ASSERT_FALSE(problem.is_discarded());
    EXPECT_EQ(problem["pointer"], "/meshes/m/data");
    EXPECT_NE(r.body().find("crashed on it (SIGSEGV)"), std::string::npos) << r.body();
    EXPECT_EQ(metric(server->port(), "trompe_workers_started_total"), started) << "the worker that read it is still the same";
    expectServed(*server);
}

TEST_F(HostileIntegrationTest, AChunkedTrailerOf64KiBIs431NotAnExit) {
    std::string body = R"({"version":1,"meshes":{},"objects":[]})";
    char size[16];
    std::snprintf(size, sizeof size, "%zx", body.size());
    std::string request = "POST /v1/render HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\nTransfer-Encoding: chunked\r\nConnection: close\r\n\r\n" +
                          std::string(size) + "\r\n" + body + "\r\n0\r\nX-Trailer: " + std::string(65536, 'a') + "\r\n\r\n";
    EXPECT_EQ(statusOf(exchange(server->port(), request)), 431);
    // Many small trailer fields adding up past the limit, too.
    std::string many = "POST /v1/render HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\nTransfer-Encoding: chunked\r\nConnection: close\r\n\r\n" +
                       std::string(size) + "\r\n" + body + "\r\n0\r\n";
    for (int i = 0; i < 4000; ++i) many += "X-T" + std::to_string(i) + ": " + std::string(30, 'b') + "\r\n";
    many += "\r\n";
    EXPECT_EQ(statusOf(exchange(server->port(), many)), 431);
    expectServed(*server);
}

TEST_F(HostileIntegrationTest, SmugglingShapesAreRefused) {
    std::string body = R"({"version":1,"meshes":{},"objects":[]})";
    // Transfer-Encoding on HTTP/1.0.
    std::string http10 =
        "POST /v1/render HTTP/1.0\r\nHost: x\r\nContent-Type: application/json\r\nTransfer-Encoding: chunked\r\n\r\n26\r\n" + body + "\r\n0\r\n\r\n";
    EXPECT_EQ(statusOf(exchange(server->port(), http10)), 400);
    // Both Content-Length and Transfer-Encoding; two Content-Lengths that disagree.
    std::string both =
        "POST /v1/render HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\nContent-Length: 5\r\nTransfer-Encoding: chunked\r\n\r\n26\r\n" + body +
        "\r\n0\r\n\r\n";
    EXPECT_EQ(statusOf(exchange(server->port(), both)), 400);
    std::string twice = "POST /v1/render HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\nContent-Length: 38\r\nContent-Length: 5\r\n\r\n" + body;
    EXPECT_EQ(statusOf(exchange(server->port(), twice)), 400);
    expectServed(*server);
}

TEST_F(HostileIntegrationTest, A413ReachesAClientStillSendingItsBody) {
    // Content-Length over the limit, and the client goes on writing before it reads (as
    // Python's http.client does): it must read the 413, not a connection reset.
    asio::io_context io;
    tcp::socket socket(io);
    socket.connect(tcp::endpoint(asio::ip::make_address("127.0.0.1"), server->port()));
    std::string header = "POST /v1/render HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\nContent-Length: 20000000\r\n\r\n";
    asio::write(socket, asio::buffer(header));
    std::string chunk(1 << 20, ' ');
    boost::system::error_code ec;
    for (int i = 0; i < 20 && !ec; ++i) asio::write(socket, asio::buffer(chunk), ec);
    EXPECT_FALSE(ec) << "the server kept reading while the client wrote: " << ec.message();
    socket.shutdown(tcp::socket::shutdown_send, ec);
    std::string answer;
    char buffer[4096];
    for (;;) {
        size_t n = socket.read_some(asio::buffer(buffer), ec);
        if (ec) break;
        answer.append(buffer, n);
    }
    EXPECT_EQ(statusOf(answer), 413) << answer << " (" << ec.message() << ")";
    expectServed(*server);
}

TEST(HostileTimeoutIntegrationTest, SlowHeadersAndBodiesGet408AndIdleConnectionsJustClose) {
    Server s({"--workers", "1", "--header-timeout-ms", "300", "--read-timeout-ms", "300"});
    std::string slowHeader = exchange(s.port(), "GET /healthz HTTP/1.1\r\nHost: x\r\n", std::chrono::seconds(5));
    EXPECT_EQ(statusOf(slowHeader), 408) << slowHeader;
    std::string slowBody = exchange(s.port(), "POST /v1/render HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\nContent-Length: 100\r\n\r\n{\"ver",
                                    std::chrono::seconds(5));
    EXPECT_EQ(statusOf(slowBody), 408) << slowBody;
    EXPECT_NE(slowBody.find("body did not arrive"), std::string::npos);
    std::string idle = exchange(s.port(), "", std::chrono::seconds(5));
    EXPECT_EQ(idle, "") << "a connection that sent nothing is closed without an answer";
    expectServed(s);
}

TEST_F(HostileIntegrationTest, CheapRequestsForGiBsAreRefusedByCostBeforeAnyAllocation) {
    // 16 checker textures of 4096² (2.4 KB of JSON; 3.2 GiB and a 504 after 30 s before).
    nlohmann::json textures, materials, objects = nlohmann::json::array();
    for (int i = 0; i < 16; ++i) {
        std::string k = std::to_string(i);
        textures["t" + k] = {{"source", {{"checker", {{"size", {4096, 4096}}}}}}};
        materials["m" + k] = {{"texture", "t" + k}};
        objects.push_back({{"mesh", "p"}, {"material", "m" + k}});
    }
    nlohmann::json scene = {
        {"version", 1}, {"meshes", {{"p", {{"primitive", "plane"}}}}}, {"textures", textures}, {"materials", materials}, {"objects", objects}};
    Response r = post(server->port(), scene.dump());
    EXPECT_EQ(r.result_int(), 422) << r.body();
    auto problem = nlohmann::json::parse(r.body());
    EXPECT_EQ(problem["type"], "urn:trompe:problem:over-budget");
    EXPECT_EQ(problem["pointer"], "/textures/t0") << "the biggest contributor (all tie; the first)";
    EXPECT_NE(problem["detail"].get<std::string>().find("256 MiB"), std::string::npos) << "it says the budget: " << problem["detail"];

    // A sphere at the triangle limit (2.2 GiB before).
    std::string sphere = R"({"version":1,"meshes":{"s":{"primitive":"sphere","slices":4096,"stacks":2048}},"objects":[{"mesh":"s"}]})";
    r = post(server->port(), sphere);
    EXPECT_EQ(r.result_int(), 422);
    EXPECT_EQ(nlohmann::json::parse(r.body())["pointer"], "/meshes/s");

    // The largest framebuffer with 4× MSAA and toon's outline pass.
    std::string frame =
        R"({"version":1,"output":{"width":4096,"height":4096,"samples":4},"shading":"toon","meshes":{"s":{"primitive":"sphere"}},"objects":[{"mesh":"s"}]})";
    r = post(server->port(), frame);
    EXPECT_EQ(r.result_int(), 422);
    EXPECT_EQ(nlohmann::json::parse(r.body())["pointer"], "/output");

    // A document of 3.5 MB holding 1.75 million values in extras (23× its size as a DOM): a worker
    // refuses it from one scan of its bytes. 256 MiB at 48 bytes a value is 5.6 million values.
    std::string values = "[0";
    values.reserve(12000000);
    for (int i = 0; i < 5600000; ++i) values += ",0";
    values += "]";
    std::string body = R"({"version":1,"meshes":{},"objects":[],"extras":)" + values + "}";
    ASSERT_GT(body.size(), size_t(64) << 10) << "over the server's pre-parse size: a worker's job";
    Server big({"--workers", "1", "--max-body", "20000000", "--max-scene-memory", "256MiB"});
    r = post(big.port(), body);
    EXPECT_EQ(r.result_int(), 422) << r.body().substr(0, 400);
    problem = nlohmann::json::parse(r.body());
    EXPECT_EQ(problem["pointer"], "/extras");
    EXPECT_EQ(problem["type"], "urn:trompe:problem:over-budget");
    expectServed(big);
    expectServed(*server);
}

// The body's values are counted as it arrives: a document over the budget gets its 422 while the
// client has sent only part of it (before, the whole upload was read, then scanned: 60 MB of "0,"
// was refused 0.14-0.21 s after its last byte). Here 12 MB are announced and 2 MB sent, then the
// client waits: the answer must come without the rest.
TEST(HostileBudgetIntegrationTest, ADocumentOverTheBudgetIsRefusedWhileItIsStillArriving) {
    // 16 MiB at 48 bytes a value: 349,525 values. 2 MB of ",0" is a million.
    Server s({"--workers", "1", "--max-body", "20000000", "--max-scene-memory", "16MiB"});
    for (const char* path : {"/v1/render", "/v1/compare"}) {
        asio::io_context io;
        tcp::socket socket(io);
        socket.connect(tcp::endpoint(asio::ip::make_address("127.0.0.1"), s.port()));
        std::string header = std::string("POST ") + path + " HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\nContent-Length: 12000000\r\n\r\n";
        std::string start = R"({"version": 1, "meshes": {}, "objects": [], "extras": [0)";
        std::string values;
        values.reserve(2 << 20);
        while (values.size() < (size_t(2) << 20)) values += ",0";
        asio::write(socket, asio::buffer(header + start + values));
        struct timeval patience {
            10, 0
        }; // the test fails, not hangs, if the server waits for the rest
        setsockopt(socket.native_handle(), SOL_SOCKET, SO_RCVTIMEO, &patience, sizeof patience);
        std::string answer;
        char buffer[4096];
        boost::system::error_code ec;
        while (answer.find("\r\n\r\n") == std::string::npos || answer.size() < answer.find("\r\n\r\n") + 200) {
            size_t n = socket.read_some(asio::buffer(buffer), ec);
            if (ec) break;
            answer.append(buffer, n);
        }
        ASSERT_EQ(statusOf(answer), 422) << path << ": " << answer.substr(0, 300) << " (" << ec.message() << ")";
        size_t body = answer.find("\r\n\r\n") + 4;
        std::string rest = answer.substr(body);
        EXPECT_NE(rest.find("over-budget"), std::string::npos) << rest;
        EXPECT_NE(rest.find("/extras"), std::string::npos) << rest;
        EXPECT_NE(rest.find("counted as it arrived"), std::string::npos) << rest;
    }
    expectServed(s);
    // A document within the budget, large and sent in pieces, is counted once and rendered.
    std::string fits = R"({"version": 1, "meshes": {"b": {"primitive": "cube"}}, "objects": [{"mesh": "b"}], "extras": [0)";
    while (fits.size() < 200000) fits += ",0";
    fits += "]}";
    EXPECT_EQ(post(s.port(), fits).result_int(), 200);
}

TEST(HostileConnectionsIntegrationTest, ConnectionsPastTheCapGet503AndTheCapFrees) {
    Server s({"--workers", "1", "--max-connections", "4"});
    std::vector<std::unique_ptr<Client>> held;
    for (int i = 0; i < 4; ++i) held.push_back(std::make_unique<Client>(s.port()));
    for (auto& c : held) EXPECT_EQ(c->request(http::verb::get, "/healthz").result_int(), 200);
    std::string refused = exchange(s.port(), "GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n", std::chrono::seconds(5));
    EXPECT_EQ(statusOf(refused), 503) << refused;
    EXPECT_NE(refused.find("Retry-After: 1"), std::string::npos);
    held.pop_back();
    std::this_thread::sleep_for(std::chrono::milliseconds(100)); // the server sees the close
    EXPECT_EQ(held.front()->request(http::verb::get, "/metrics").result_int(), 200);
    Client again(s.port());
    EXPECT_EQ(again.request(http::verb::get, "/healthz").result_int(), 200) << "a freed slot is taken";
    std::string metrics = again.request(http::verb::get, "/metrics").body();
    EXPECT_NE(metrics.find("\ntrompe_connections_refused_total 1\n"), std::string::npos) << metrics;
    EXPECT_NE(metrics.find("\ntrompe_connections_open 4\n"), std::string::npos);
}

TEST(HostileConnectionsIntegrationTest, ExhaustedFileDescriptorsNeitherSpinNorLoseTheWorkers) {
    // 64 descriptors in all and a cap set above them: accept itself fails (EMFILE).
    Server s({"--workers", "1", "--max-connections", "1000"}, ServerOptions{{}, 64});
    Client keeper(s.port());
    ASSERT_EQ(keeper.request(http::verb::get, "/readyz").result_int(), 200);
    std::vector<std::unique_ptr<asio::io_context>> ios;
    std::vector<std::unique_ptr<tcp::socket>> fillers;
    for (int i = 0; i < 80; ++i) {
        ios.push_back(std::make_unique<asio::io_context>());
        fillers.push_back(std::make_unique<tcp::socket>(*ios.back()));
        boost::system::error_code ec;
        fillers.back()->connect(tcp::endpoint(asio::ip::make_address("127.0.0.1"), s.port()), ec);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    // The worker dies while no descriptor is free: its respawn fails, and must be retried.
    std::string pids = readFile("/proc/" + std::to_string(s.pid()) + "/task/" + std::to_string(s.pid()) + "/children");
    ASSERT_FALSE(pids.empty());
    ::kill(std::stoi(pids), SIGKILL);
    // Until the pool has seen the death and failed to respawn (asked on the one connection held:
    // a new one would not be accepted); a render sent before that is the kill's casualty, a 500.
    for (auto until = Clock::now() + std::chrono::seconds(20); Clock::now() < until;) {
        std::string metrics = keeper.request(http::verb::get, "/metrics").body();
        if (metrics.find("\ntrompe_worker_spawn_failures_total 0\n") == std::string::npos) break;
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    Response during = keeper.request(http::verb::post, "/v1/render", smallScene(8));
    EXPECT_EQ(during.result_int(), 503) << "no worker can start: answered at once, not queued forever: " << during.body();
    fillers.clear();
    ios.clear();
    // The listener resumes and the pool recovers by itself.
    auto deadline = Clock::now() + std::chrono::seconds(20);
    int ready = 0;
    while (Clock::now() < deadline && ready != 200) {
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
        try {
            ready = Client(s.port()).request(http::verb::get, "/readyz").result_int();
        } catch (const std::exception&) {
        }
    }
    EXPECT_EQ(ready, 200) << "the pool recovered";
    expectServed(s);
    double backoffs = metric(s.port(), "trompe_accept_backoffs_total");
    EXPECT_GE(backoffs, 1) << "accept failed and the listener paused";
    EXPECT_LT(backoffs, 60) << "paused with back-off, not spun (a spinning loop counts thousands a second)";
    EXPECT_GE(metric(s.port(), "trompe_worker_spawn_failures_total"), 1);
}

TEST(HostileWorkersIntegrationTest, ACrashLoopingPoolIsVisibleAndFailsRendersAtOnce) {
    Server s({"--workers", "1"}, ServerOptions{{"TROMPE_TEST_WORKER_FAILS=1"}, 0, false});
    auto deadline = Clock::now() + std::chrono::seconds(10);
    while (Clock::now() < deadline && metric(s.port(), "trompe_workers_crash_looping") < 1) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    EXPECT_EQ(metric(s.port(), "trompe_workers_crash_looping"), 1);
    Client c(s.port());
    Response ready = c.request(http::verb::get, "/readyz");
    EXPECT_EQ(ready.result_int(), 503);
    auto status = nlohmann::json::parse(ready.body())["status"];
    EXPECT_TRUE(status == "unavailable" || status == "starting") << status;
    Response r = c.request(http::verb::post, "/v1/render", smallScene(8));
    EXPECT_EQ(r.result_int(), 503) << r.body();
    EXPECT_FALSE(r[http::field::retry_after].empty());
    EXPECT_TRUE(alive(s.pid()));
}

TEST(HostileWorkersIntegrationTest, QueuedRendersGetADeadline) {
    Server s({"--workers", "1", "--deadline-ms", "2500", "--queue-deadline-ms", "300"});
    auto hung = std::async(std::launch::async, [&] { return post(s.port(), smallScene(8), {{"X-Trompe-Test", "hang"}}).result_int(); });
    s.waitForInFlight(1);
    Response queued = post(s.port(), smallScene(8));
    EXPECT_EQ(queued.result_int(), 503) << queued.body();
    EXPECT_NE(queued.body().find("waited 300 ms"), std::string::npos) << queued.body();
    EXPECT_EQ(metric(s.port(), "trompe_jobs_expired_total"), 1);
    EXPECT_EQ(hung.get(), 504) << "the running one keeps its own deadline";
}

namespace {

// The server's worker processes (its children), as /proc lists them.
std::vector<pid_t> workersOf(const Server& server) {
    std::istringstream children(readFile("/proc/" + std::to_string(server.pid()) + "/task/" + std::to_string(server.pid()) + "/children"));
    std::vector<pid_t> pids;
    for (pid_t pid = 0; children >> pid;) pids.push_back(pid);
    return pids;
}

// Polls `done` on the server's /metrics until it holds or `within` passes; whether it held.
bool metricsReach(const Server& server, std::chrono::milliseconds within, const std::function<bool(const Server&)>& done) {
    for (auto until = Clock::now() + within; Clock::now() < until;) {
        if (done(server)) return true;
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return done(server);
}

} // namespace

// A SIGSTOPped worker (a debugger, a frozen cgroup) was replaced only when a job sent to it met
// the 30 s render deadline, and never while idle: half the capacity gone. Its heartbeat stops, so
// the pool replaces it within seconds, idle or not.
TEST(HostileWorkersIntegrationTest, AStoppedIdleWorkerIsReplacedWithinSeconds) {
    Server s({"--workers", "2"});
    auto bothReady = [](const Server& server) { return metric(server.port(), "trompe_workers_ready") == 2; };
    ASSERT_TRUE(metricsReach(s, std::chrono::seconds(20), bothReady));
    std::vector<pid_t> before = workersOf(s);
    ASSERT_EQ(before.size(), 2u);
    ASSERT_EQ(::kill(before[0], SIGSTOP), 0);
    EXPECT_TRUE(metricsReach(s, std::chrono::seconds(10), [&](const Server& server) {
        return metric(server.port(), "trompe_worker_unresponsive_total") == 1 && bothReady(server);
    })) << "within 10 s of the stop, a third of the render deadline";
    std::vector<pid_t> after = workersOf(s);
    EXPECT_EQ(std::count(after.begin(), after.end(), before[0]), 0) << "the stopped worker is gone";
    EXPECT_EQ(std::count(after.begin(), after.end(), before[1]), 1) << "the other one was left alone";
    EXPECT_EQ(metric(s.port(), "trompe_worker_crashes_total"), 0);
    expectServed(s);
}

// A worker busy past the heartbeat's limit keeps beating (its render is cut by its deadline
// alone, a 504); one stopped in the middle of a render is replaced before that deadline, and its
// request answered 503 to be retried.
TEST(HostileWorkersIntegrationTest, ARenderingWorkerKeepsItsDeadlineAndAStoppedOneIsReplacedBeforeIt) {
    Server s({"--workers", "1", "--deadline-ms", "6000"});
    EXPECT_EQ(post(s.port(), smallScene(8), {{"X-Trompe-Test", "hang"}}).result_int(), 504) << "busy for 6 s: beating all along";
    EXPECT_EQ(metric(s.port(), "trompe_worker_unresponsive_total"), 0);
    ASSERT_TRUE(metricsReach(s, std::chrono::seconds(20), [](const Server& server) { return metric(server.port(), "trompe_workers_ready") == 1; }));
    auto stopped = std::async(std::launch::async, [&] { return post(s.port(), smallScene(8), {{"X-Trompe-Test", "hang"}}); });
    s.waitForInFlight(1);
    std::vector<pid_t> worker = workersOf(s);
    ASSERT_EQ(worker.size(), 1u);
    ASSERT_EQ(::kill(worker[0], SIGSTOP), 0);
    Response answer = stopped.get();
    EXPECT_EQ(answer.result_int(), 503) << "before the 6 s deadline: " << answer.body();
    EXPECT_NE(answer.body().find("worker-unresponsive"), std::string::npos) << answer.body();
    EXPECT_FALSE(answer[http::field::retry_after].empty());
    EXPECT_EQ(metric(s.port(), "trompe_worker_unresponsive_total"), 1);
    expectServed(s);
}

// A worker whose memory runs out (here its address space, 200 MiB above what it holds, as
// `prlimit --as` sets it) answers the render it cannot allocate at once, 503 with Retry-After (a
// capacity failure, not a bad scene), and is kept: its state is sound, and the next render is its.
TEST(HostileWorkersIntegrationTest, AWorkerOutOfMemoryAnswers503AtOnceAndIsKept) {
    Server s({"--workers", "1", "--deadline-ms", "8000"});
    ASSERT_TRUE(metricsReach(s, std::chrono::seconds(20), [](const Server& server) { return metric(server.port(), "trompe_workers_ready") == 1; }));
    std::vector<pid_t> worker = workersOf(s);
    ASSERT_EQ(worker.size(), 1u);
    std::istringstream statm(readFile("/proc/" + std::to_string(worker[0]) + "/statm"));
    size_t pages = 0;
    ASSERT_TRUE(statm >> pages);
    rlimit limit{};
    limit.rlim_cur = limit.rlim_max = rlim_t(pages) * rlim_t(sysconf(_SC_PAGESIZE)) + (rlim_t(200) << 20);
    ASSERT_EQ(prlimit(worker[0], RLIMIT_AS, &limit, nullptr), 0) << std::strerror(errno);
    const std::string big = R"({"version": 1, "output": {"width": 4096, "height": 4096, "samples": 4, "color_space": "srgb", "channels": 4,
        "background": [0, 0, 0, 0]}, "meshes": {"s": {"primitive": "sphere"}}, "objects": [{"mesh": "s"}]})";
    Response answer = post(s.port(), big);
    EXPECT_EQ(answer.result_int(), 503) << "not the 8 s deadline's 504: " << answer.body();
    EXPECT_FALSE(answer[http::field::retry_after].empty());
    EXPECT_EQ(workersOf(s), worker) << "the worker is kept";
    EXPECT_EQ(metric(s.port(), "trompe_worker_crashes_total"), 0);
    expectServed(s);
}

TEST(HostileFloodIntegrationTest, AFloodIsAnsweredOrShedNeverDropped) {
    // 24 clients × 15 renders against one worker and a queue of 4: every request gets its image
    // or a 503 with Retry-After, every image is the same bytes, and the service is ready after.
    Server s({"--workers", "1", "--queue", "4", "--response-cache", "0"}); // every request to the worker
    std::string scene = smallScene(32);
    std::string reference = post(s.port(), scene).body();
    std::vector<std::future<std::pair<int, int>>> clients;
    for (int c = 0; c < 24; ++c)
        clients.push_back(std::async(std::launch::async, [&] {
            int served = 0, shed = 0;
            auto client = std::make_unique<Client>(s.port());
            for (int i = 0; i < 15; ++i) {
                Response r = client->request(http::verb::post, "/v1/render", scene);
                if (r.result_int() == 200 && r.body() == reference) ++served;
                if (r.result_int() == 503 && r[http::field::retry_after] == "1") ++shed;
                if (!r.keep_alive()) client = std::make_unique<Client>(s.port());
            }
            return std::pair{served, shed};
        }));
    int served = 0, shed = 0;
    for (auto& c : clients) {
        auto [a, b] = c.get();
        served += a, shed += b;
    }
    EXPECT_EQ(served + shed, 24 * 15) << served << " served, " << shed << " shed";
    EXPECT_GT(served, 0);
    EXPECT_GT(shed, 0) << "a queue of 4 cannot hold 24 clients: some were shed";
    Client c(s.port());
    EXPECT_EQ(c.request(http::verb::get, "/readyz").result_int(), 200);
}

TEST(HostileWorkersIntegrationTest, ACrashedWorkerLeavesItsLastJobsForReproducingIt) {
    std::string dir = ::testing::TempDir() + "trompe-crash-" + std::to_string(getpid());
    std::filesystem::create_directories(dir);
    Server s({"--workers", "1", "--crash-dir", dir});
    std::string first = smallScene(8), second = smallScene(9);
    ASSERT_EQ(post(s.port(), first).result_int(), 200);
    Response crashed = post(s.port(), second, {{"X-Trompe-Test", "crash"}});
    EXPECT_EQ(crashed.result_int(), 500);
    std::vector<std::string> kept;
    for (const auto& e : std::filesystem::directory_iterator(dir)) kept.push_back(e.path().filename().string());
    std::sort(kept.begin(), kept.end());
    ASSERT_EQ(kept.size(), 2u) << "the render before and the one it died on";
    EXPECT_NE(kept[0].find("-6-0.json"), std::string::npos) << kept[0] << ": SIGABRT, the oldest first";
    EXPECT_EQ(readFile(dir + "/" + kept[0]), first);
    EXPECT_EQ(readFile(dir + "/" + kept[1]), second);
    std::filesystem::remove_all(dir);
    expectServed(s);
}

TEST_F(HostileIntegrationTest, AnExceptionInAHandlerIsA500AndTheServiceGoesOn) {
    double before = metric(server->port(), "trompe_internal_errors_total");
    Response r = post(server->port(), smallScene(8), {{"X-Trompe-Test", "throw"}});
    EXPECT_EQ(r.result_int(), 500);
    EXPECT_EQ(nlohmann::json::parse(r.body())["type"], "urn:trompe:problem:internal-error");
    EXPECT_EQ(metric(server->port(), "trompe_internal_errors_total"), before + 1);
    expectServed(*server);
}

TEST(HostileSignalsIntegrationTest, SigtermAndSighupAnswerDrainingDuringTheGraceThenExitZero) {
    for (int signal : {SIGTERM, SIGHUP}) {
        Server s({"--workers", "1", "--drain-grace-ms", "1500"});
        Client c(s.port());
        ASSERT_EQ(c.request(http::verb::get, "/readyz").result_int(), 200);
        ::kill(s.pid(), signal);
        std::this_thread::sleep_for(std::chrono::milliseconds(200));
        Client probe(s.port()); // still accepted during the grace
        Response ready = probe.request(http::verb::get, "/readyz");
        EXPECT_EQ(ready.result_int(), 503) << "signal " << signal;
        EXPECT_EQ(nlohmann::json::parse(ready.body())["status"], "draining");
        Client renderer(s.port());
        Response render = renderer.request(http::verb::post, "/v1/render", smallScene(8));
        EXPECT_EQ(render.result_int(), 503);
        EXPECT_FALSE(render[http::field::retry_after].empty());
        int status = 0;
        waitpid(s.pid(), &status, 0);
        EXPECT_TRUE(WIFEXITED(status)) << "signal " << signal;
        EXPECT_EQ(WEXITSTATUS(status), 0);
        s.forget();
    }
}
