// Routing without sockets or workers: statuses, problem+json shape, negotiation, request ids.
#include "server/Router.h"
#include "assets/Base64.h"

#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>

using namespace trompe;

namespace {

const std::string validScene = R"({"version": 1, "meshes": {"b": {"primitive": "cube"}}, "objects": [{"mesh": "b"}]})";

struct Fixture {
    ServerConfig config;
    Metrics metrics;
    Services services{config, nullptr, metrics, "test-build", false};

    std::variant<Response, RenderRequest> call(http::verb verb, const std::string& target, const std::string& body = "",
                                               const std::string& contentType = "application/json", const std::string& accept = "") {
        Request req{verb, target, 11};
        if (!contentType.empty()) req.set(http::field::content_type, contentType);
        if (!accept.empty()) req.set(http::field::accept, accept);
        req.body() = body;
        return route(req, services);
    }
    Response response(http::verb verb, const std::string& target, const std::string& contentType = "application/json", const std::string& accept = "") {
        auto r = call(verb, target, "{}", contentType, accept);
        EXPECT_TRUE(std::holds_alternative<Response>(r)) << target;
        return std::holds_alternative<Response>(r) ? std::get<Response>(r) : Response{};
    }
};

} // namespace

TEST(RouterTest, NegotiationByQValuesTiesGoToPng) {
    EXPECT_EQ(negotiate(""), Representation::Png);
    EXPECT_EQ(negotiate("*/*"), Representation::Png);
    EXPECT_EQ(negotiate("application/json"), Representation::Json);
    EXPECT_EQ(negotiate("image/png, application/json"), Representation::Png);
    EXPECT_EQ(negotiate("image/png;q=0.5, application/json;q=0.9"), Representation::Json);
    EXPECT_EQ(negotiate("application/*"), Representation::Json);
    EXPECT_EQ(negotiate("image/*;q=0.1, */*;q=0.2"), Representation::Json) << "the most specific range decides png's q";
    EXPECT_EQ(negotiate("text/html"), std::nullopt);
    EXPECT_EQ(negotiate("image/png;q=0, application/json;q=0"), std::nullopt);
}

TEST(RouterTest, RenderChecksContentTypeAndAccept) {
    Fixture f;
    auto ok = f.call(http::verb::post, "/v1/render", validScene, "application/json; charset=utf-8", "application/json");
    ASSERT_TRUE(std::holds_alternative<RenderRequest>(ok));
    EXPECT_EQ(std::get<RenderRequest>(ok).representation, Representation::Json);
    EXPECT_EQ(f.response(http::verb::post, "/v1/render", "text/plain").result_int(), 415);
    EXPECT_EQ(f.response(http::verb::post, "/v1/render", "").result_int(), 415);
    EXPECT_EQ(f.response(http::verb::post, "/v1/render", "application/json", "text/html").result_int(), 406);
    f.services.draining = true;
    EXPECT_EQ(f.response(http::verb::post, "/v1/render").result_int(), 503);
}

TEST(RouterTest, TestHooksOnlyWhenEnabled) {
    Fixture f;
    Request req{http::verb::post, "/v1/render", 11};
    req.set(http::field::content_type, "application/json");
    req.set("X-Trompe-Test", "crash");
    req.body() = validScene;
    EXPECT_EQ(std::get<RenderRequest>(route(req, f.services)).kind, JobKind::Render);
    f.config.testHooks = true;
    EXPECT_EQ(std::get<RenderRequest>(route(req, f.services)).kind, JobKind::TestCrash);
}

TEST(RouterTest, SmallInvalidScenesAreAnsweredBeforeTheyQueue) {
    Fixture f;
    auto invalid = f.call(http::verb::post, "/v1/render", R"({"version": 1, "meshes": {"b": {"primitive": "cube", "size": -1}}, "objects": [{"mesh": "b"}]})");
    ASSERT_TRUE(std::holds_alternative<Response>(invalid)) << "answered here, not by a worker";
    Response r = std::get<Response>(invalid);
    EXPECT_EQ(r.result_int(), 422);
    EXPECT_EQ(r[http::field::content_type], "application/problem+json");
    EXPECT_EQ(nlohmann::json::parse(r.body())["errors"][0]["pointer"], "/meshes/b/size");
    auto notJson = f.call(http::verb::post, "/v1/render", R"({"version": )");
    ASSERT_TRUE(std::holds_alternative<Response>(notJson));
    EXPECT_EQ(std::get<Response>(notJson).result_int(), 400);
    // Mesh files and textures are the worker's to read: a valid scene naming a bad file queues.
    EXPECT_TRUE(std::holds_alternative<RenderRequest>(
        f.call(http::verb::post, "/v1/render", R"({"version": 1, "meshes": {"b": {"format": "obj", "data": "v 0 0 0\n"}}, "objects": [{"mesh": "b"}]})")));
    // Above the limit the worker parses alone, so the network thread never parses a big body.
    f.config.preParseBytes = 16;
    EXPECT_TRUE(std::holds_alternative<RenderRequest>(f.call(http::verb::post, "/v1/render", R"({"version": 2, "meshes": {}, "objects": []})")));
}

TEST(RouterTest, CompareAnswersJsonAndChecksItsBodyFirst) {
    Fixture f;
    const std::string body = R"({"expected": "data:image/png;base64,AAAA", "actual": "data:image/png;base64,AAAA", "metrics": ["ssim"]})";
    auto ok = f.call(http::verb::post, "/v1/compare", body, "application/json", "image/png, application/json;q=0.5");
    ASSERT_TRUE(std::holds_alternative<RenderRequest>(ok));
    EXPECT_EQ(std::get<RenderRequest>(ok).kind, JobKind::Compare);
    EXPECT_EQ(std::get<RenderRequest>(ok).representation, Representation::Json);
    EXPECT_TRUE(std::holds_alternative<RenderRequest>(f.call(http::verb::post, "/v1/compare", body)));
    auto png = f.call(http::verb::post, "/v1/compare", body, "application/json", "image/png");
    ASSERT_TRUE(std::holds_alternative<Response>(png));
    EXPECT_EQ(std::get<Response>(png).result_int(), 406);
    auto bad = f.call(http::verb::post, "/v1/compare",
                      R"({"expected": {"version": 1, "meshes": {}, "objects": [{"mesh": "x"}]}, "actual": 3, "metrics": ["psnr", "snr"]})");
    ASSERT_TRUE(std::holds_alternative<Response>(bad));
    Response r = std::get<Response>(bad);
    EXPECT_EQ(r.result_int(), 422);
    auto problems = nlohmann::json::parse(r.body())["errors"];
    ASSERT_EQ(problems.size(), 3u) << r.body();
    EXPECT_EQ(problems[0]["pointer"], "/expected/objects/0/mesh") << "a scene's problems point under /expected";
    EXPECT_EQ(problems[1]["pointer"], "/actual");
    EXPECT_EQ(problems[2]["pointer"], "/metrics/1");
    EXPECT_EQ(f.response(http::verb::get, "/v1/compare").result_int(), 405);
}

// The contract travels with the code: docs/scene-format.md, served as it is.
TEST(RouterTest, TheContractIsServedAsMarkdown) {
    Fixture f;
    Response doc = f.response(http::verb::get, "/v1/docs/scene-format");
    ASSERT_EQ(doc.result_int(), 200);
    EXPECT_EQ(doc[http::field::content_type], "text/markdown; charset=utf-8");
    std::ifstream file(TROMPE_SOURCE_DIR "/docs/scene-format.md", std::ios::binary);
    std::string text((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
    ASSERT_FALSE(text.empty());
    EXPECT_EQ(doc.body(), text);
    EXPECT_NE(text.find("## views (version 1.1)"), std::string::npos);
    EXPECT_EQ(f.response(http::verb::post, "/v1/docs/scene-format").result_int(), 405);
}

TEST(RouterTest, OpenApiDescribesEveryRouteAndTheScenePageRenders) {
    Fixture f;
    Response api = f.response(http::verb::get, "/v1/openapi.json");
    ASSERT_EQ(api.result_int(), 200);
    auto doc = nlohmann::json::parse(api.body());
    EXPECT_EQ(doc["openapi"], "3.1.0");
    for (const char* path : {"/v1/render", "/v1/compare", "/v1/schema", "/v1/openapi.json", "/v1/docs/scene-format", "/v1/examples", "/v1/examples/{name}",
                             "/healthz", "/readyz", "/metrics", "/"})
        EXPECT_TRUE(doc["paths"].contains(path)) << path;
    // Every metric the compare parser knows is in the document's enum, and no other.
    auto names = doc["components"]["schemas"]["CompareRequest"]["properties"]["metrics"]["items"]["enum"];
    for (const auto& name : names) {
        auto r = f.call(http::verb::post, "/v1/compare",
                        nlohmann::json{{"expected", "data:image/png;base64,A"}, {"actual", "data:image/png;base64,A"}, {"metrics", {name}}}.dump());
        EXPECT_TRUE(std::holds_alternative<RenderRequest>(r)) << name;
    }
    EXPECT_EQ(names.size(), 7u);
    Response page = f.response(http::verb::get, "/");
    ASSERT_EQ(page.result_int(), 200);
    EXPECT_EQ(page[http::field::content_type], "text/html; charset=utf-8");
    EXPECT_NE(page.body().find("fetch(\"/v1/render\""), std::string::npos) << "the page renders through the API";
    EXPECT_EQ(f.response(http::verb::post, "/").result_int(), 405);
}

TEST(RouterTest, StatusesForOtherEndpoints) {
    Fixture f;
    EXPECT_EQ(f.response(http::verb::get, "/healthz").result_int(), 200);
    EXPECT_EQ(f.response(http::verb::get, "/readyz").result_int(), 503) << "no workers";
    EXPECT_EQ(f.response(http::verb::get, "/v1/schema").result_int(), 200);
    EXPECT_EQ(f.response(http::verb::get, "/v1/examples").result_int(), 200);
    EXPECT_EQ(f.response(http::verb::get, "/v1/examples/phong-sphere").result_int(), 200);
    EXPECT_EQ(f.response(http::verb::get, "/v1/examples/nope").result_int(), 404);
    EXPECT_EQ(f.response(http::verb::get, "/nope").result_int(), 404);
    Response r = f.response(http::verb::get, "/v1/render");
    EXPECT_EQ(r.result_int(), 405);
    EXPECT_EQ(r[http::field::allow], "POST, OPTIONS");
    EXPECT_EQ(f.response(http::verb::delete_, "/healthz").result_int(), 405);
    EXPECT_EQ(f.response(http::verb::get, "/metrics").result_int(), 200);
    EXPECT_EQ(f.response(http::verb::post, "/v1/compare").result_int(), 422) << "{} lacks expected and actual";
}

TEST(RouterTest, SchemaIsServedAsValidJson) {
    Fixture f;
    Response r = f.response(http::verb::get, "/v1/schema");
    auto schema = nlohmann::json::parse(r.body());
    EXPECT_EQ(schema["$schema"], "https://json-schema.org/draft/2020-12/schema");
    EXPECT_EQ(r[http::field::content_type], "application/schema+json");
}

TEST(RouterTest, ProblemJsonShape) {
    Response r = problemResponse(422, "invalid-scene", "The scene is not valid", {{"/a/b", "first"}, {"/c", "second"}});
    EXPECT_EQ(r[http::field::content_type], "application/problem+json");
    auto j = nlohmann::json::parse(r.body());
    EXPECT_EQ(j["status"], 422);
    EXPECT_EQ(j["title"], "The scene is not valid");
    EXPECT_EQ(j["pointer"], "/a/b");
    EXPECT_EQ(j["detail"], "first");
    ASSERT_EQ(j["errors"].size(), 2u);
    EXPECT_EQ(j["errors"][1]["pointer"], "/c");
    EXPECT_TRUE(j["type"].get<std::string>().find("invalid-scene") != std::string::npos);
}

TEST(RouterTest, RequestIdsAreEchoedOnlyWhenWellFormed) {
    Request req{http::verb::get, "/healthz", 11};
    req.set("X-Request-Id", "abc-123.x");
    EXPECT_EQ(requestIdFor(req), "abc-123.x");
    req.set("X-Request-Id", "bad id\x01");
    std::string fresh = requestIdFor(req);
    EXPECT_EQ(fresh.size(), 16u);
    EXPECT_NE(fresh, requestIdFor(req)) << "fresh ids differ";
}

TEST(RouterTest, RenderResponsesCarryEtagTimingAndVary) {
    Fixture f;
    RenderRequest request{"", Representation::Png};
    JobOutcome outcome;
    outcome.result.png = "PNGBYTES";
    outcome.sceneHash = "abc";
    Response png = renderResponse(request, outcome, f.services);
    EXPECT_EQ(png[http::field::content_type], "image/png");
    EXPECT_EQ(png[http::field::vary], "Accept");
    EXPECT_NE(std::string(png["Server-Timing"]).find("draw;dur="), std::string::npos);
    request.representation = Representation::Json;
    Response json = renderResponse(request, outcome, f.services);
    EXPECT_NE(png[http::field::etag], json[http::field::etag]) << "the representation is part of the ETag";
    EXPECT_EQ(nlohmann::json::parse(json.body())["png"], "data:image/png;base64," + base64Encode("PNGBYTES"));
    outcome.sceneHash = "abd";
    EXPECT_NE(renderResponse(request, outcome, f.services)[http::field::etag], json[http::field::etag]);
    outcome.result.problems.push_back({.pointer = "", .detail = "late", .status = 504, .type = "deadline-exceeded", .title = "late"});
    EXPECT_EQ(renderResponse(request, outcome, f.services).result_int(), 504);
}

TEST(RouterTest, OptionsAndTheCorsPreflightOnlyForAllowedOrigins) {
    auto preflight = [](Fixture& f, const std::string& target, const std::string& origin) {
        Request req{http::verb::options, target, 11};
        if (!origin.empty()) req.set(http::field::origin, origin);
        req.set(http::field::access_control_request_method, "POST");
        auto r = route(req, f.services);
        EXPECT_TRUE(std::holds_alternative<Response>(r));
        return std::get<Response>(r);
    };
    Fixture closed; // the default: no origin is allowed
    Response plain = preflight(closed, "/v1/render", "https://grader.example.edu");
    EXPECT_EQ(plain.result_int(), 204);
    EXPECT_EQ(plain[http::field::allow], "POST, OPTIONS");
    EXPECT_EQ(plain.count(http::field::access_control_allow_methods), 0u) << "no CORS unless configured";
    EXPECT_EQ(preflight(closed, "/nope", "").result_int(), 404);

    Fixture open;
    open.config.corsOrigins = {"https://grader.example.edu"};
    Response allowed = preflight(open, "/v1/compare", "https://grader.example.edu");
    EXPECT_EQ(allowed.result_int(), 204);
    EXPECT_EQ(allowed[http::field::access_control_allow_methods], "POST, OPTIONS");
    EXPECT_NE(std::string(allowed[http::field::access_control_allow_headers]).find("Content-Type"), std::string::npos);
    EXPECT_EQ(preflight(open, "/v1/examples/house", "https://grader.example.edu")[http::field::allow], "GET, HEAD, OPTIONS");
    EXPECT_EQ(preflight(open, "/v1/render", "https://evil.example").count(http::field::access_control_allow_methods), 0u);

    // On answers: the origin echoed with Vary: Origin, or * with no Vary; never for other origins.
    Response answer{http::status::ok, 11};
    answer.set(http::field::vary, "Accept");
    addCorsHeaders("https://grader.example.edu", open.config, answer);
    EXPECT_EQ(answer[http::field::access_control_allow_origin], "https://grader.example.edu");
    EXPECT_EQ(answer[http::field::vary], "Accept, Origin");
    EXPECT_NE(std::string(answer[http::field::access_control_expose_headers]).find("X-Request-Id"), std::string::npos);
    Response other{http::status::ok, 11};
    addCorsHeaders("https://evil.example", open.config, other);
    addCorsHeaders("", open.config, other);
    EXPECT_EQ(other.count(http::field::access_control_allow_origin), 0u);
    Fixture any;
    any.config.corsOrigins = {"*"};
    Response star{http::status::ok, 11};
    addCorsHeaders("https://anyone.example", any.config, star);
    EXPECT_EQ(star[http::field::access_control_allow_origin], "*");
    EXPECT_EQ(star.count(http::field::vary), 0u);
}

TEST(RouterTest, JobDurationsAreAPrometheusHistogram) {
    Fixture f;
    for (double seconds : {0.003, 0.03, 0.005, 40.0}) f.metrics.renderJobSeconds.observe(seconds);
    f.metrics.compareJobSeconds.observe(0.2);
    std::string text = f.response(http::verb::get, "/metrics").body();
    auto has = [&](const std::string& line) { return text.find(line + "\n") != std::string::npos; };
    EXPECT_TRUE(has("# TYPE trompe_job_duration_seconds histogram"));
    EXPECT_TRUE(has(R"(trompe_job_duration_seconds_bucket{kind="render",le="0.005"} 2)")) << "le is inclusive\n" << text;
    EXPECT_TRUE(has(R"(trompe_job_duration_seconds_bucket{kind="render",le="0.025"} 2)"));
    EXPECT_TRUE(has(R"(trompe_job_duration_seconds_bucket{kind="render",le="0.05"} 3)")) << "cumulative";
    EXPECT_TRUE(has(R"(trompe_job_duration_seconds_bucket{kind="render",le="30"} 3)"));
    EXPECT_TRUE(has(R"(trompe_job_duration_seconds_bucket{kind="render",le="+Inf"} 4)")) << "beyond the last bound";
    EXPECT_TRUE(has(R"(trompe_job_duration_seconds_count{kind="render"} 4)"));
    EXPECT_TRUE(has(R"(trompe_job_duration_seconds_sum{kind="render"} 40.038)"));
    EXPECT_TRUE(has(R"(trompe_job_duration_seconds_bucket{kind="compare",le="0.1"} 0)"));
    EXPECT_TRUE(has(R"(trompe_job_duration_seconds_bucket{kind="compare",le="0.25"} 1)"));
}
