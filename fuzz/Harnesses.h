// The fuzz harnesses, one function each: called by the libFuzzer entries (fuzz/fuzz_*.cpp) and
// by FuzzRegressionTest, which replays every kept crasher (fuzz/regressions/<harness>/) in the
// normal test suite.
#pragma once

#include "assets/MeshImport.h"
#include "assets/TextureImage.h"
#include "protocol/CanonicalScene.h"
#include "protocol/CompareRequest.h"
#include "protocol/JsonText.h"
#include "server/Admission.h"
#include "server/Router.h"
#include <boost/beast/_experimental/test/stream.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <nlohmann/json.hpp>

#include <cstddef>
#include <cstdint>

namespace trompe::fuzz {

namespace beast = boost::beast;

// Problems written as an answer writes them (they quote input: this must never throw).
inline void serialise(const std::vector<Problem>& list) {
    nlohmann::json problems = nlohmann::json::array();
    for (const Problem& p : list) problems.push_back({{"pointer", p.pointer}, {"detail", p.detail}});
    (void)jsonText(problems);
}

// A scene body as POST /v1/render gets it: parsed with the service's value budget, problems
// serialised as the answer would be, and, when valid, canonicalised (the ETag) and costed.
inline int fuzzSceneParser(const uint8_t* data, size_t size) {
    std::string_view body(reinterpret_cast<const char*>(data), size);
    ParseResult parsed = parseScene(body, ParseBudget{1u << 20});
    serialise(parsed.problems);
    if (parsed.ok()) {
        (void)canonicalSceneJson(*parsed.value);
        (void)admit(*parsed.value, size_t(768) << 20);
    }
    return 0;
}

// A POST /v1/compare body: parsed with the service's value budget, problems serialised.
inline int fuzzCompareRequest(const uint8_t* data, size_t size) {
    std::string_view body(reinterpret_cast<const char*>(data), size);
    CompareParseResult parsed = parseCompareRequest(body, ParseBudget{1u << 20});
    serialise(parsed.problems);
    return 0;
}

// The HTTP front without sockets: bytes read by Beast's parser exactly as a session reads them
// (the same header limit, body limit and read-buffer cap), requests pipelined one after another,
// each routed as the server routes it and its answer serialised. An exception escaping Beast (the
// 64 KiB trailer's std::length_error) or the router is a crash here.
inline int fuzzHttp(const uint8_t* data, size_t size) {
    static ServerConfig config = [] {
        ServerConfig c;
        c.maxBodyBytes = 1u << 20;
        c.corsOrigins = {"https://a.example"};
        return c;
    }();
    static Metrics metrics;
    Services services{config, nullptr, metrics, "fuzz", false};
    boost::asio::io_context io;
    beast::test::stream client(io), server(io);
    client.connect(server);
    client.write_some(boost::asio::buffer(data, size));
    client.close();
    beast::flat_buffer buffer{64 * 1024}; // as HttpSession's
    for (int i = 0; i < 16; ++i) {
        http::request_parser<http::string_body> parser;
        parser.header_limit(64 * 1024);
        parser.body_limit(config.maxBodyBytes);
        beast::error_code ec;
        http::read(server, buffer, parser, ec);
        if (ec) break;
        Request request = parser.release();
        if (request.method() == http::verb::head) request.method(http::verb::get);
        auto routed = route(request, services);
        if (auto* res = std::get_if<Response>(&routed)) {
            addCorsHeaders("https://a.example", config, *res);
            res->prepare_payload();
            beast::test::stream sink(io);
            http::write(sink, *res, ec);
        }
        if (!request.keep_alive()) break;
    }
    return 0;
}

// A mesh file's bytes as a scene embeds them: the first byte picks the format (obj, gltf/glb,
// ply, stl), the rest is the file, read by the same importers and checks as a worker's.
inline int fuzzMeshImport(const uint8_t* data, size_t size) {
    if (size < 1) return 0;
    // An endless loop in Assimp is refused in 0.2 s of CPU: its relatives in the corpus must not
    // each spend seconds of a short fuzz run (at 2 s, CI's 8 s ran 63 inputs).
    static const bool budget = (setImportCpuBudget(std::chrono::milliseconds(200)), true);
    (void)budget;
    static const MeshFileFormat formats[] = {MeshFileFormat::Obj, MeshFileFormat::Gltf, MeshFileFormat::Ply, MeshFileFormat::Stl};
    Scene scene;
    MeshFile file;
    file.format = formats[data[0] % 4];
    file.data = std::string(reinterpret_cast<const char*>(data + 1), size - 1);
    scene.meshes["m"].source = std::move(file);
    Object object;
    object.mesh = "m";
    scene.objects.push_back(object);
    serialise(importMeshFiles(scene));
    return 0;
}

// Image bytes as a texture or a compare image gets them: the PNG/JPEG header checks, then the
// decoder, with the service's limits.
inline int fuzzImageDecode(const uint8_t* data, size_t size) {
    std::string bytes(reinterpret_cast<const char*>(data), size);
    Texture texture;
    ImageSource source;
    source.bytes = bytes;
    texture.source = source;
    (void)decodeTexture(texture);
    (void)declaredImage(bytes);
    return 0;
}

} // namespace trompe::fuzz
