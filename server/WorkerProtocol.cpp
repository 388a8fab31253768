#include "WorkerProtocol.h"

#include "protocol/JsonText.h"

#include <nlohmann/json.hpp>

#include <cerrno>
#include <cstring>
#include <unistd.h>

namespace trompe::worker {

namespace {

void put32(std::string& s, uint32_t v) {
    for (int i = 0; i < 4; ++i) s += char((v >> (8 * i)) & 0xff);
}
void put64(std::string& s, uint64_t v) {
    for (int i = 0; i < 8; ++i) s += char((v >> (8 * i)) & 0xff);
}
uint64_t get(const uint8_t* p, int n) {
    uint64_t v = 0;
    for (int i = n - 1; i >= 0; --i) v = (v << 8) | p[i];
    return v;
}

bool writeAll(int fd, const char* data, size_t size) {
    while (size > 0) {
        ssize_t n = ::write(fd, data, size);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) return false;
        data += n;
        size -= size_t(n);
    }
    return true;
}

bool readAll(int fd, char* data, size_t size) {
    while (size > 0) {
        ssize_t n = ::read(fd, data, size);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) return false;
        data += n;
        size -= size_t(n);
    }
    return true;
}

} // namespace

std::string encodeHeader(Kind kind, uint64_t length) {
    std::string s;
    put32(s, magic);
    put32(s, uint32_t(kind));
    put64(s, length);
    return s;
}

std::optional<Header> decodeHeader(const uint8_t* bytes) {
    if (get(bytes, 4) != magic) return std::nullopt;
    return Header{Kind(uint32_t(get(bytes + 4, 4))), get(bytes + 8, 8)};
}

std::string encodeResult(const JobResult& job, const std::string& sceneHash) {
    nlohmann::json j;
    j["problems"] = nlohmann::json::array();
    for (const Problem& p : job.problems)
        j["problems"].push_back({{"pointer", p.pointer}, {"detail", p.detail}, {"status", p.status}, {"type", p.type}, {"title", p.title}});
    if (job.byteOffset) j["offset"] = *job.byteOffset;
    j["width"] = job.width;
    j["height"] = job.height;
    j["timings"] = {
        {"parse", job.parseMs}, {"upload", job.stages.uploadMs}, {"draw", job.stages.drawMs}, {"readback", job.stages.readbackMs}, {"encode", job.encodeMs}};
    j["scene_hash"] = sceneHash;
    if (!job.json.empty()) j["json"] = job.json;
    if (!job.referenceCache.empty()) j["reference_cache"] = job.referenceCache;
    if (const auto& c = job.renderCache; c.present)
        j["render_cache"] = {{"mesh_hits", c.meshHits},
                             {"mesh_misses", c.meshMisses},
                             {"texture_hits", c.textureHits},
                             {"texture_misses", c.textureMisses},
                             {"evictions", c.evictions},
                             {"bytes", c.bytes},
                             {"budget", c.budget},
                             {"framebuffer_hits", c.framebufferHits},
                             {"framebuffer_allocations", c.framebufferAllocations},
                             {"framebuffer_bytes", c.framebufferBytes},
                             {"framebuffer_budget", c.framebufferBudget}};
    // Several images: their names and lengths here, their bytes after the colour PNG, in order.
    std::string images;
    if (!job.views.empty()) {
        j["views"] = nlohmann::json::array();
        for (const EncodedView& view : job.views) {
            nlohmann::json v = {{"name", view.name},
                                {"near", view.near ? nlohmann::json(*view.near) : nlohmann::json()},
                                {"far", view.far ? nlohmann::json(*view.far) : nlohmann::json()},
                                {"images", nlohmann::json::array()}};
            for (const auto& [buffer, png] : view.pngs) {
                v["images"].push_back({{"buffer", int(buffer)}, {"bytes", png.size()}});
                images += png;
            }
            j["views"].push_back(std::move(v));
        }
    }
    return jsonText(j) + "\n" + job.png + images;
}

bool decodeResult(const std::string& payload, JobResult& job, std::string& sceneHash) {
    size_t newline = payload.find('\n');
    if (newline == std::string::npos) return false;
    auto j = nlohmann::json::parse(payload.begin(), payload.begin() + std::ptrdiff_t(newline), nullptr, false);
    if (j.is_discarded() || !j.is_object()) return false;
    try {
        for (auto& p : j.at("problems"))
            job.problems.push_back({p.at("pointer").get<std::string>(), p.at("detail").get<std::string>(), p.at("status").get<int>(),
                                    p.at("type").get<std::string>(), p.at("title").get<std::string>()});
        if (j.contains("offset")) job.byteOffset = j["offset"].get<size_t>();
        job.width = j.at("width").get<int>();
        job.height = j.at("height").get<int>();
        auto& t = j.at("timings");
        job.parseMs = t.at("parse").get<double>();
        job.stages.uploadMs = t.at("upload").get<double>();
        job.stages.drawMs = t.at("draw").get<double>();
        job.stages.readbackMs = t.at("readback").get<double>();
        job.encodeMs = t.at("encode").get<double>();
        sceneHash = j.at("scene_hash").get<std::string>();
        if (j.contains("json")) job.json = j["json"].get<std::string>();
        if (j.contains("reference_cache")) job.referenceCache = j["reference_cache"].get<std::string>();
        if (j.contains("render_cache")) {
            auto& c = j["render_cache"];
            auto& out = job.renderCache;
            out.present = true;
            out.meshHits = c.at("mesh_hits").get<uint64_t>(), out.meshMisses = c.at("mesh_misses").get<uint64_t>();
            out.textureHits = c.at("texture_hits").get<uint64_t>(), out.textureMisses = c.at("texture_misses").get<uint64_t>();
            out.evictions = c.at("evictions").get<uint64_t>(), out.bytes = c.at("bytes").get<uint64_t>(), out.budget = c.at("budget").get<uint64_t>();
            out.framebufferHits = c.at("framebuffer_hits").get<uint64_t>(), out.framebufferAllocations = c.at("framebuffer_allocations").get<uint64_t>();
            out.framebufferBytes = c.at("framebuffer_bytes").get<uint64_t>(), out.framebufferBudget = c.at("framebuffer_budget").get<uint64_t>();
        }
        size_t imageBytes = 0;
        if (j.contains("views"))
            for (auto& v : j["views"]) {
                EncodedView view;
                view.name = v.at("name").get<std::string>();
                if (!v.at("near").is_null()) view.near = v["near"].get<double>();
                if (!v.at("far").is_null()) view.far = v["far"].get<double>();
                for (auto& image : v.at("images")) {
                    int buffer = image.at("buffer").get<int>();
                    if (buffer < 0 || buffer > int(Buffer::Uv)) return false; // Uv: the last
                    view.pngs.emplace_back(Buffer(buffer), std::string());
                    view.pngs.back().second.resize(image.at("bytes").get<size_t>()); // sized now, filled below
                    imageBytes += view.pngs.back().second.size();
                }
                job.views.push_back(std::move(view));
            }
        size_t rest = payload.size() - newline - 1;
        if (imageBytes > rest) return false;
        job.png = payload.substr(newline + 1, rest - imageBytes);
        size_t at = payload.size() - imageBytes;
        for (EncodedView& view : job.views)
            for (auto& [buffer, png] : view.pngs) {
                payload.copy(png.data(), png.size(), at);
                at += png.size();
            }
    } catch (const nlohmann::json::exception&) {
        return false;
    }
    return true;
}

bool writeFrame(int fd, Kind kind, const std::string& payload) {
    std::string header = encodeHeader(kind, payload.size());
    return writeAll(fd, header.data(), header.size()) && writeAll(fd, payload.data(), payload.size());
}

bool readFrame(int fd, Kind& kind, std::string& payload, uint64_t maxLength) {
    uint8_t header[headerSize];
    if (!readAll(fd, reinterpret_cast<char*>(header), headerSize)) return false;
    auto h = decodeHeader(header);
    if (!h || h->length > maxLength) return false;
    kind = h->kind;
    payload.resize(h->length);
    return readAll(fd, payload.data(), payload.size());
}

} // namespace trompe::worker
