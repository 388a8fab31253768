#include "Routes.h"

#include "CachedRenders.h"
#include "Cors.h"
#include "Examples.h"
#include "MetricsExposition.h"
#include "OpenApiDocument.h"
#include "Readiness.h"
#include "RenderIntake.h"
#include "protocol/Schema.h"
#include "server/StaticText.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <iterator>
#include <string_view>

namespace trompe {

using nlohmann::json;

namespace {

Routed getPage(Request&, Services&, const std::string&, bool) {
    // The page talks to this service only: no script, style, font or image from elsewhere.
    Response res = makeResponse(http::status::ok, "text/html; charset=utf-8", indexHtml);
    res.set("Content-Security-Policy", "default-src 'none'; connect-src 'self'; img-src 'self' data: blob:; style-src 'unsafe-inline'; "
                                       "script-src 'unsafe-inline'; base-uri 'none'; form-action 'none'; frame-ancestors 'none'");
    return res;
}

Routed getExamples(Request&, Services&, const std::string&, bool) {
    json list = json::array();
    for (const Example& e : examples()) list.push_back({{"name", e.name}, {"href", "/v1/examples/" + e.name}});
    return jsonResponse(http::status::ok, list);
}

Routed getExample(Request&, Services&, const std::string& path, bool) {
    std::string name = path.substr(std::string_view("/v1/examples/").size());
    for (const Example& e : examples())
        if (e.name == name) return makeResponse(http::status::ok, "application/json", e.json);
    return problemResponse(404, "not-found", "No such example", {{"", "there is no example named \"" + name + "\"; GET /v1/examples lists them"}});
}

// Every resource: its path (or, ending in '/', the prefix of its paths), the methods it answers
// and its handler. GET routes answer HEAD too; every route answers OPTIONS, and 405 otherwise.
struct Route {
    std::string_view path;
    bool prefix;
    http::verb method; // post, or get (GET and HEAD)
    Routed (*handler)(Request&, Services&, const std::string& path, bool bodyCounted);
};

const Route routes[] = {
    {"/v1/render", false, http::verb::post, postRender},
    {"/v1/compare", false, http::verb::post, postRender},
    {"/v1/schema", false, http::verb::get,
     [](Request&, Services&, const std::string&, bool) -> Routed { return makeResponse(http::status::ok, "application/schema+json", schemaText); }},
    {"/v1/openapi.json", false, http::verb::get,
     [](Request&, Services&, const std::string&, bool) -> Routed { return makeResponse(http::status::ok, "application/json", openapiDocument()); }},
    {"/v1/docs/scene-format", false, http::verb::get,
     [](Request&, Services&, const std::string&, bool) -> Routed { return makeResponse(http::status::ok, "text/markdown; charset=utf-8", sceneFormatText); }},
    {"/v1/examples", false, http::verb::get, getExamples},
    {"/v1/examples/", true, http::verb::get, getExample},
    {"/v1/renders/", true, http::verb::get,
     [](Request& request, Services& services, const std::string& path, bool) -> Routed { return cachedPng(request, path, services); }},
    {"/healthz", false, http::verb::get, [](Request&, Services&, const std::string&, bool) -> Routed { return healthzResponse(); }},
    {"/readyz", false, http::verb::get, [](Request&, Services& services, const std::string&, bool) -> Routed { return readyzResponse(services); }},
    {"/metrics", false, http::verb::get, [](Request&, Services& services, const std::string&, bool) -> Routed { return metricsResponse(services); }},
    {"/", false, http::verb::get, getPage},
};

} // namespace

Routed route(Request& request, Services& services, bool bodyCounted) {
    std::string target(request.target());
    std::string path = target.substr(0, target.find('?'));
    http::verb method = request.method();
    auto found = std::find_if(std::begin(routes), std::end(routes), [&](const Route& r) { return r.prefix ? path.rfind(r.path, 0) == 0 : path == r.path; });
    if (found == std::end(routes)) return problemResponse(404, "not-found", "Not found", {{"", "no resource at " + path}});
    const Route& r = *found;
    bool get = method == http::verb::get || method == http::verb::head;
    if (r.method == http::verb::get ? get : method == r.method) return r.handler(request, services, path, bodyCounted);
    // OPTIONS (RFC 9110 §9.3.7, and the CORS preflight when the origin is allowed), else 405.
    const std::string allow = r.method == http::verb::get ? "GET, HEAD, OPTIONS" : "POST, OPTIONS";
    if (method != http::verb::options) {
        Response res = problemResponse(405, "method-not-allowed", "Method not allowed",
                                       {{"", std::string(http::to_string(method)) + " is not allowed on " + path + " (allowed: " + allow + ")"}});
        res.set(http::field::allow, allow);
        return res;
    }
    Response res{http::status::no_content, 11};
    res.set(http::field::allow, allow);
    auto origin = request.find(http::field::origin);
    if (origin != request.end()) addCorsPreflightHeaders(std::string_view(origin->value().data(), origin->value().size()), services.config, allow, res);
    return res;
}

} // namespace trompe
