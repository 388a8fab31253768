#include "PlyReader.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstring>
#include <optional>

namespace trompe {

namespace {

enum class Type { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };

std::optional<Type> typeNamed(std::string_view name) {
    static const std::pair<const char*, Type> table[] = {
        {"char", Type::Int8},     {"int8", Type::Int8},       {"uchar", Type::UInt8},    {"uint8", Type::UInt8},
        {"short", Type::Int16},   {"int16", Type::Int16},     {"ushort", Type::UInt16},  {"uint16", Type::UInt16},
        {"int", Type::Int32},     {"int32", Type::Int32},     {"uint", Type::UInt32},    {"uint32", Type::UInt32},
        {"float", Type::Float32}, {"float32", Type::Float32}, {"double", Type::Float64}, {"float64", Type::Float64}};
    for (auto& [n, t] : table)
        if (name == n) return t;
    return std::nullopt;
}

size_t sizeOf(Type t) {
    static const size_t sizes[] = {1, 1, 2, 2, 4, 4, 4, 8};
    return sizes[int(t)];
}

bool isInteger(Type t) {
    return t != Type::Float32 && t != Type::Float64;
}

// What an integer colour channel is divided by.
double maxOf(Type t) {
    static const double max[] = {127, 255, 32767, 65535, 2147483647.0, 4294967295.0, 1, 1};
    return max[int(t)];
}

struct Property {
    std::string name;
    Type type = Type::Float32;
    bool list = false;
    Type countType = Type::UInt8;
};

struct Element {
    std::string name;
    uint64_t count = 0;
    std::vector<Property> properties;
};

enum class Format { Ascii, LittleEndian, BigEndian };

// Values from the body, ascii tokens or binary fields; every read is bounded by what remains.
class Body {
public:
    Body(std::string_view data, Format format) : data_(data), format_(format) {}

    size_t remaining() const { return data_.size() - at_; }
    bool binary() const { return format_ != Format::Ascii; }

    bool read(Type type, double& out, std::string& error) {
        if (format_ == Format::Ascii) return readToken(type, out, error);
        size_t n = sizeOf(type);
        if (remaining() < n) return fail(error, "the data ends early");
        unsigned char b[8];
        std::memcpy(b, data_.data() + at_, n);
        at_ += n;
        bool little = format_ == Format::LittleEndian;
        uint64_t bits = 0;
        for (size_t i = 0; i < n; ++i) bits |= uint64_t(b[little ? i : n - 1 - i]) << (8 * i);
        switch (type) {
        case Type::Int8:
            out = double(int8_t(bits));
            break;
        case Type::UInt8:
            out = double(uint8_t(bits));
            break;
        case Type::Int16:
            out = double(int16_t(bits));
            break;
        case Type::UInt16:
            out = double(uint16_t(bits));
            break;
        case Type::Int32:
            out = double(int32_t(bits));
            break;
        case Type::UInt32:
            out = double(uint32_t(bits));
            break;
        case Type::Float32: {
            uint32_t b32 = uint32_t(bits);
            float f;
            std::memcpy(&f, &b32, 4);
            out = f;
            break;
        }
        case Type::Float64:
            std::memcpy(&out, &bits, 8);
            break;
        }
        return true;
    }

    // Where the reader is, for messages: a byte offset into the body.
    size_t offset() const { return at_; }

private:
    static bool fail(std::string& error, std::string message) {
        error = std::move(message);
        return false;
    }

    bool readToken(Type type, double& out, std::string& error) {
        while (at_ < data_.size() && std::isspace(static_cast<unsigned char>(data_[at_]))) ++at_;
        if (at_ == data_.size()) return fail(error, "the data ends early");
        size_t start = at_;
        while (at_ < data_.size() && !std::isspace(static_cast<unsigned char>(data_[at_]))) ++at_;
        std::string_view token = data_.substr(start, at_ - start);
        const char* first = token.data();
        if (!token.empty() && token[0] == '+') ++first;
        auto [end, ec] = std::from_chars(first, token.data() + token.size(), out);
        if (ec != std::errc() || end != token.data() + token.size())
            return fail(error, "\"" + std::string(token.substr(0, 32)) + "\" at data byte " + std::to_string(start) + " is not a number");
        if (isInteger(type) && (out != std::floor(out) || !std::isfinite(out)))
            return fail(error, "\"" + std::string(token.substr(0, 32)) + "\" at data byte " + std::to_string(start) + " is not an integer");
        return true;
    }

    std::string_view data_;
    Format format_;
    size_t at_ = 0;
};

std::string trimmed(std::string_view line) {
    while (!line.empty() && std::isspace(static_cast<unsigned char>(line.back()))) line.remove_suffix(1);
    return std::string(line);
}

std::vector<std::string> words(std::string_view line) {
    std::vector<std::string> out;
    size_t i = 0;
    while (i < line.size()) {
        while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i]))) ++i;
        size_t start = i;
        while (i < line.size() && !std::isspace(static_cast<unsigned char>(line[i]))) ++i;
        if (i > start) out.emplace_back(line.substr(start, i - start));
    }
    return out;
}

} // namespace

Expected<InlineMesh> readPly(std::string_view bytes) {
    // The header: lines up to "end_header".
    std::optional<Format> format;
    std::vector<Element> elements;
    size_t at = 0, bodyStart = std::string_view::npos;
    for (int lineNumber = 1; at < bytes.size(); ++lineNumber) {
        size_t eol = bytes.find('\n', at);
        std::string_view line = bytes.substr(at, eol == std::string_view::npos ? std::string_view::npos : eol - at);
        at = eol == std::string_view::npos ? bytes.size() : eol + 1;
        std::string where = "header line " + std::to_string(lineNumber);
        std::vector<std::string> w = words(line);
        if (lineNumber == 1) {
            if (w.size() != 1 || w[0] != "ply") return unexpected(std::string("not a PLY file: it does not start with a \"ply\" line"));
            continue;
        }
        if (w.empty() || w[0] == "comment" || w[0] == "obj_info") continue;
        if (w[0] == "end_header") {
            bodyStart = at;
            break;
        }
        if (w[0] == "format") {
            if (w.size() != 3 || w[2] != "1.0") return unexpected(where + ": expected \"format <ascii|binary_little_endian|binary_big_endian> 1.0\"");
            if (w[1] == "ascii")
                format = Format::Ascii;
            else if (w[1] == "binary_little_endian")
                format = Format::LittleEndian;
            else if (w[1] == "binary_big_endian")
                format = Format::BigEndian;
            else
                return unexpected(where + ": unknown format \"" + w[1] + "\"");
        } else if (w[0] == "element") {
            if (w.size() != 3 || w[2].size() > 12 || w[2].find_first_not_of("0123456789") != std::string::npos)
                return unexpected(where + ": expected \"element <name> <count>\"");
            elements.push_back({w[1], std::stoull(w[2]), {}});
        } else if (w[0] == "property") {
            if (elements.empty()) return unexpected(where + ": a property before any element");
            Property p;
            std::optional<Type> type, count;
            if (w.size() == 5 && w[1] == "list" && (count = typeNamed(w[2])) && (type = typeNamed(w[3])) && isInteger(*count))
                p = {w[4], *type, true, *count};
            else if (w.size() == 3 && (type = typeNamed(w[1])))
                p = {w[2], *type};
            else
                return unexpected(where + ": expected \"property <type> <name>\" or \"property list <integer type> <type> <name>\"");
            elements.back().properties.push_back(p);
        } else {
            return unexpected(where + ": unknown keyword \"" + trimmed(w[0]).substr(0, 32) + "\"");
        }
    }
    if (bodyStart == std::string_view::npos) return unexpected(std::string("the PLY header has no end_header line"));
    if (!format) return unexpected(std::string("the PLY header has no format line"));

    // Each instance of an element with properties takes at least a byte: counts beyond that are
    // refused before any work is done.
    Body body(bytes.substr(bodyStart), *format);
    uint64_t instances = 0;
    for (const Element& e : elements)
        if (!e.properties.empty()) instances += e.count;
    if (instances > body.remaining())
        return unexpected("the PLY header declares " + std::to_string(instances) + " element instances, more than its " + std::to_string(body.remaining()) +
                          " bytes of data can hold");

    InlineMesh mesh;
    bool sawVertex = false;
    std::string error;
    for (const Element& e : elements) {
        bool isVertex = e.name == "vertex" && !sawVertex, isFace = e.name == "face";
        auto find = [&](std::initializer_list<const char*> names) -> int {
            for (const char* n : names)
                for (size_t i = 0; i < e.properties.size(); ++i)
                    if (!e.properties[i].list && e.properties[i].name == n) return int(i);
            return -1;
        };
        int x = -1, y = -1, z = -1, nx = -1, ny = -1, nz = -1, u = -1, v = -1, r = -1, g = -1, b = -1, a = -1, indices = -1;
        if (isVertex) {
            sawVertex = true;
            x = find({"x"}), y = find({"y"}), z = find({"z"});
            if (x < 0 || y < 0 || z < 0) return unexpected(std::string("the PLY vertex element has no x, y and z"));
            nx = find({"nx"}), ny = find({"ny"}), nz = find({"nz"});
            u = find({"s", "u", "texture_u", "texture_s", "tx"}), v = find({"t", "v", "texture_v", "texture_t", "ty"});
            r = find({"red", "diffuse_red", "r"}), g = find({"green", "diffuse_green", "g"}), b = find({"blue", "diffuse_blue", "b"});
            a = find({"alpha", "diffuse_alpha", "a"});
            mesh.positions.reserve(size_t(e.count) * 3);
        }
        if (isFace)
            for (size_t i = 0; i < e.properties.size(); ++i)
                if (e.properties[i].list && (e.properties[i].name == "vertex_indices" || e.properties[i].name == "vertex_index")) indices = int(i);
        bool normals = nx >= 0 && ny >= 0 && nz >= 0, uvs = u >= 0 && v >= 0, colors = r >= 0 && g >= 0 && b >= 0;
        if (e.properties.empty()) continue;
        std::vector<double> values(e.properties.size());
        std::vector<double> list;
        for (uint64_t instance = 0; instance < e.count; ++instance) {
            for (size_t i = 0; i < e.properties.size(); ++i) {
                const Property& p = e.properties[i];
                if (!p.list) {
                    if (!body.read(p.type, values[i], error)) return unexpected("element " + e.name + " " + std::to_string(instance) + ": " + error);
                    continue;
                }
                double n = 0;
                if (!body.read(p.countType, n, error)) return unexpected("element " + e.name + " " + std::to_string(instance) + ": " + error);
                // Each item takes a byte or more (its size in binary): a longer list cannot be there.
                if (n < 0 || n * double(body.binary() ? sizeOf(p.type) : 1) > double(body.remaining()))
                    return unexpected("element " + e.name + " " + std::to_string(instance) + ": a list of " + std::to_string(int64_t(n)) +
                                      " items, more than the data can hold");
                bool keep = int(i) == indices;
                list.clear();
                for (int64_t k = 0; k < int64_t(n); ++k) {
                    double item = 0;
                    if (!body.read(p.type, item, error)) return unexpected("element " + e.name + " " + std::to_string(instance) + ": " + error);
                    if (keep) list.push_back(item);
                }
                if (keep) {
                    for (double index : list)
                        if (index < 0 || index >= 4294967295.0 || index != std::floor(index))
                            return unexpected("face " + std::to_string(instance) + ": " + std::to_string(index) + " is not a vertex index");
                    for (size_t k = 1; k + 1 < list.size(); ++k)
                        mesh.indices.insert(mesh.indices.end(), {uint32_t(list[0]), uint32_t(list[k]), uint32_t(list[k + 1])});
                }
            }
            if (!isVertex) continue;
            mesh.positions.insert(mesh.positions.end(), {values[x], values[y], values[z]});
            if (normals) mesh.normals.insert(mesh.normals.end(), {float(values[nx]), float(values[ny]), float(values[nz])});
            if (uvs) mesh.uvs.insert(mesh.uvs.end(), {float(values[u]), float(values[v])});
            if (colors) {
                auto channel = [&](int i) { return float(values[i] / maxOf(e.properties[i].type)); };
                mesh.colors.insert(mesh.colors.end(), {channel(r), channel(g), channel(b), a >= 0 ? channel(a) : 1.0f});
            }
        }
    }
    if (!sawVertex) return unexpected(std::string("the PLY file has no vertex element"));
    return mesh;
}

} // namespace trompe
