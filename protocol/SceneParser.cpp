#include "SceneParser.h"

#include "JsonScan.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <initializer_list>
#include <iterator>
#include <set>
#include <sstream>
#include <unordered_map>
#include <utility>

namespace trompe {

// ordered_json keeps members in document order, so problems are listed in the order a reader meets them.
using json = nlohmann::ordered_json;

std::string escapePointerToken(std::string_view token) {
    std::string out;
    out.reserve(token.size());
    for (char c : token) {
        if (c == '~')
            out += "~0";
        else if (c == '/')
            out += "~1";
        else
            out += c;
    }
    return out;
}

// Triangles a mesh will have once built (SCENE-FORMAT.md's tessellations), without building it.
size_t triangleCountOf(const Mesh& mesh) {
    if (auto* in = std::get_if<InlineMesh>(&mesh.source)) return (in->indices.empty() ? in->positions.size() / 3 : in->indices.size()) / 3;
    auto* prim = std::get_if<Primitive>(&mesh.source);
    if (!prim) return 0;
    size_t slices = size_t(prim->slices), stacks = size_t(prim->stacks), n = size_t(prim->subdivisions);
    switch (prim->kind) {
    case PrimitiveKind::Sphere:
        return 2 * slices * stacks - 2 * slices;
    case PrimitiveKind::Cylinder:
        return 2 * slices + (prim->caps ? 2 * slices : 0);
    case PrimitiveKind::Cone:
        return slices + (prim->caps ? slices : 0);
    case PrimitiveKind::Cube:
        return 12;
    case PrimitiveKind::Plane:
        return 2 * n * n;
    case PrimitiveKind::Torus:
        return 2 * slices * stacks;
    case PrimitiveKind::House:
        return 16; // the format's list: 9 faces, 7 quads and 2 gables
    }
    return 0;
}

const Material& Scene::materialOf(const Object& object) const {
    static const Material defaults;
    if (!object.material) return defaults;
    auto it = materials.find(*object.material);
    return it == materials.end() ? defaults : it->second;
}

const char* bufferName(Buffer buffer) {
    switch (buffer) {
    case Buffer::Color:
        return "color";
    case Buffer::Depth:
        return "depth";
    case Buffer::Normal:
        return "normal";
    case Buffer::ObjectId:
        return "object_id";
    }
    return "color";
}

bool Output::wants(Buffer buffer) const {
    return std::find(buffers.begin(), buffers.end(), buffer) != buffers.end();
}

std::vector<View> Scene::renderedViews() const {
    if (!views.empty()) return views;
    return {View{"default", camera}};
}

bool Scene::severalImages() const {
    return views.size() > 1 || output.buffers.size() != 1 || output.buffers[0] != Buffer::Color;
}

namespace {

constexpr size_t maxProblems = 100;
constexpr int maxDepth = 64;

// ---------------------------------------------------------------------------------------------
// JSON text → DOM, rejecting duplicate keys and excessive nesting with the byte offset.

struct JsonSyntaxError {
    std::string detail;
    size_t offset;
};

// A char iterator that publishes how far the lexer has read, so that errors found by the
// parser callback (duplicate keys, depth) can name a byte offset too.
class CountingIterator {
public:
    using iterator_category = std::forward_iterator_tag;
    using value_type = char;
    using difference_type = std::ptrdiff_t;
    using pointer = const char*;
    using reference = const char&;

    CountingIterator(const char* p, const char* base, size_t* position) : p_(p), base_(base), position_(position) {}
    reference operator*() const { return *p_; }
    CountingIterator& operator++() {
        ++p_;
        *position_ = size_t(p_ - base_);
        return *this;
    }
    CountingIterator operator++(int) {
        auto copy = *this;
        ++*this;
        return copy;
    }
    bool operator==(const CountingIterator& other) const { return p_ == other.p_; }
    bool operator!=(const CountingIterator& other) const { return p_ != other.p_; }

private:
    const char* p_;
    const char* base_;
    size_t* position_;
};

// The document, built from nlohmann's SAX events with a depth limit and duplicate-key detection.
// Not its parser callback: in 3.11 the callback parser's end_object scans the parent container
// each time (an array of 100,000 objects took ~6 s to parse). Nor its plain DOM builder: that
// inserts each key with ordered_map's linear find (100,000 meshes took 8 s). Keys are checked
// for duplicates here, in a set, and appended.
class CheckedDomBuilder {
public:
    CheckedDomBuilder(json& root, const size_t& position) : root_(root), position_(position) {}

    bool null() { return value(nullptr); }
    bool boolean(bool v) { return value(v); }
    bool number_integer(json::number_integer_t v) { return value(v); }
    bool number_unsigned(json::number_unsigned_t v) { return value(v); }
    bool number_float(json::number_float_t v, const std::string&) { return value(v); }
    bool string(std::string& v) { return value(std::move(v)); }
    bool binary(json::binary_t& v) { return value(std::move(v)); }

    bool start_object(std::size_t) {
        enter();
        keys_.emplace_back();
        open_.push_back(place(json::value_t::object));
        return true;
    }
    bool key(std::string& k) {
        if (!keys_.back().insert(k).second) fail("duplicate key \"" + k + "\"");
        // ordered_map is a vector of pairs: append, since the key is known to be new.
        auto& members = static_cast<std::vector<std::pair<const std::string, json>>&>(*open_.back()->get_ptr<json::object_t*>());
        members.emplace_back(std::move(k), nullptr);
        member_ = &members.back().second;
        return true;
    }
    bool end_object() {
        keys_.pop_back();
        return close();
    }
    bool start_array(std::size_t) {
        enter();
        open_.push_back(place(json::value_t::array));
        return true;
    }
    bool end_array() { return close(); }

    template <class Exception> bool parse_error(std::size_t, const std::string&, const Exception& e) {
        throw e; // the concrete parse_error or out_of_range, as json::parse throws them
    }

    std::optional<JsonSyntaxError> error;

private:
    // Where a new value goes: the root, the open array's end, or the member whose key came last.
    template <class V> json* place(V&& v) {
        if (open_.empty()) {
            root_ = json(std::forward<V>(v));
            return &root_;
        }
        json& container = *open_.back();
        if (container.is_array()) {
            auto& items = *container.get_ptr<json::array_t*>();
            items.emplace_back(std::forward<V>(v));
            return &items.back();
        }
        *member_ = json(std::forward<V>(v));
        return member_;
    }
    template <class V> bool value(V&& v) {
        place(std::forward<V>(v));
        return true;
    }
    void enter() {
        if (open_.size() >= size_t(maxDepth)) fail("nesting deeper than " + std::to_string(maxDepth) + " levels");
    }
    bool close() {
        open_.pop_back();
        return true;
    }
    [[noreturn]] void fail(std::string detail) {
        error = JsonSyntaxError{std::move(detail), position_};
        throw std::runtime_error("checked parse");
    }

    json& root_;
    const size_t& position_;
    std::vector<json*> open_; // the containers being filled, outermost first
    json* member_ = nullptr;
    std::vector<std::set<std::string>> keys_;
};

std::variant<json, JsonSyntaxError> parseJson(std::string_view text) {
    size_t position = 0;
    json result;
    CheckedDomBuilder handler(result, position);
    const char* base = text.data();
    CountingIterator first(base, base, &position), last(base + text.size(), base, &position);
    try {
        json::sax_parse(first, last, &handler, nlohmann::detail::input_format_t::json, /*strict=*/true, /*ignore_comments=*/false);
        return result;
    } catch (const json::parse_error& e) {
        std::string what = e.what();
        // nlohmann prefixes "[json.exception.parse_error.101] parse error at line 1, column 2: "
        auto colon = what.find(": ");
        std::string detail = colon == std::string::npos ? what : what.substr(colon + 2);
        size_t offset = e.byte == 0 ? 0 : e.byte - 1;
        return JsonSyntaxError{"not valid JSON: " + detail, offset};
    } catch (const json::out_of_range& e) {
        return JsonSyntaxError{"not valid JSON: a number is out of the range of a double", position};
    } catch (const std::runtime_error&) {
        if (handler.error) return *handler.error;
        return JsonSyntaxError{"not valid JSON", position};
    }
}

// ---------------------------------------------------------------------------------------------
// Validation: every reader reports into one Problems list and keeps going, so that a client
// sees everything wrong at once.

class Problems {
public:
    void add(std::string pointer, std::string detail) {
        if (list_.size() >= maxProblems) return;
        list_.push_back({std::move(pointer), std::move(detail)});
    }
    bool empty() const { return list_.empty(); }
    std::vector<Problem>& list() { return list_; }

private:
    std::vector<Problem> list_;
};

std::string join(const std::string& pointer, std::string_view key) {
    return pointer + "/" + escapePointerToken(key);
}
std::string join(const std::string& pointer, size_t index) {
    return pointer + "/" + std::to_string(index);
}

// "/meshes/ball/radius" → "meshes/ball/radius", for messages that name the place.
std::string place(const std::string& pointer) {
    return pointer.empty() ? "scene" : pointer.substr(1);
}

const char* typeName(const json& v) {
    switch (v.type()) {
    case json::value_t::null:
        return "null";
    case json::value_t::boolean:
        return "a boolean";
    case json::value_t::string:
        return "a string";
    case json::value_t::array:
        return "an array";
    case json::value_t::object:
        return "an object";
    case json::value_t::binary:
        return "binary";
    case json::value_t::discarded:
        return "discarded";
    default:
        return "a number";
    }
}

std::string formatNumber(double x) {
    std::ostringstream s;
    s << x;
    return s.str();
}

template <class E> using EnumTable = std::initializer_list<std::pair<const char*, E>>;

template <class E> std::string enumChoices(EnumTable<E> table) {
    std::string out;
    for (auto& [name, value] : table) {
        if (!out.empty()) out += ", ";
        out += '"';
        out += name;
        out += '"';
    }
    return out;
}

bool isInteger(const json& v) {
    if (v.is_number_integer()) return true;
    if (!v.is_number_float()) return false;
    double d = v.get<double>();
    return std::isfinite(d) && d == std::floor(d) && std::fabs(d) < 9.0e15;
}

// Why an unknown key is not a typo: the names the format reserves for later versions
// (SCENE-FORMAT.md, Conformance), by where they stand.
std::string laterVersionNote(const std::string& pointer, const std::string& key) {
    auto parent = [&](const char* collection) { // "/lights/3" for "lights"
        std::string prefix = std::string("/") + collection + "/";
        return pointer.rfind(prefix, 0) == 0 && pointer.find('/', prefix.size()) == std::string::npos;
    };
    if ((pointer == "/output" && key == "bit_depth") || (parent("lights") && key == "shadows") || (parent("materials") && key == "alpha_mode") ||
        (parent("objects") && key == "instances"))
        return "\"" + key + "\" is reserved for a later version of the format";
    return "";
}

// Reads the fields of one JSON object; reports unknown keys once at construction.
class ObjectReader {
public:
    ObjectReader(Problems& problems, const json& value, std::string pointer, std::initializer_list<const char*> allowed)
        : problems_(problems), value_(value), pointer_(std::move(pointer)) {
        ok_ = value.is_object();
        if (!ok_) {
            problems_.add(pointer_, place(pointer_) + " must be an object, not " + typeName(value));
            return;
        }
        for (auto& member : value.items()) {
            const std::string& key = member.key();
            if (key == "$schema" || key == "extras") continue;
            bool known = std::any_of(allowed.begin(), allowed.end(), [&](const char* k) { return key == k; });
            if (!known && !laterVersionNote(pointer_, key).empty()) {
                problems_.add(join(pointer_, key), place(pointer_) + ": " + laterVersionNote(pointer_, key));
            } else if (!known) {
                std::string choices;
                for (const char* k : allowed) choices += std::string(choices.empty() ? "" : ", ") + k;
                problems_.add(join(pointer_, key), place(pointer_) + ": unknown key \"" + key + "\" (expected one of: " + choices + ")");
            }
        }
    }

    bool ok() const { return ok_; }
    const std::string& pointer() const { return pointer_; }
    std::string at(std::string_view key) const { return join(pointer_, key); }
    bool has(const char* key) const { return ok_ && value_.contains(key); }
    const json& get(const char* key) const { return value_.at(key); }

    bool require(const char* key) {
        if (!ok_) return false;
        if (value_.contains(key)) return true;
        problems_.add(pointer_, place(pointer_) + ": missing required key \"" + key + "\"");
        return false;
    }

    bool number(const char* key, double& out, double lo, double hi, bool loExclusive = false) {
        if (!has(key)) return false;
        return readNumber(get(key), at(key), out, lo, hi, loExclusive);
    }

    bool integer(const char* key, int& out, int lo, int hi) {
        if (!has(key)) return false;
        return readInteger(problems_, get(key), at(key), out, lo, hi);
    }

    bool boolean(const char* key, bool& out) {
        if (!has(key)) return false;
        const json& v = get(key);
        if (!v.is_boolean()) {
            problems_.add(at(key), place(at(key)) + " must be true or false, not " + typeName(v));
            return false;
        }
        out = v.get<bool>();
        return true;
    }

    bool string(const char* key, std::string& out) {
        if (!has(key)) return false;
        const json& v = get(key);
        if (!v.is_string()) {
            problems_.add(at(key), place(at(key)) + " must be a string, not " + typeName(v));
            return false;
        }
        out = v.get<std::string>();
        return true;
    }

    template <class E> bool enumeration(const char* key, E& out, EnumTable<E> table) {
        if (!has(key)) return false;
        return readEnum(problems_, get(key), at(key), out, table);
    }

    template <size_t N> bool vector(const char* key, std::array<double, N>& out, double lo = -HUGE_VAL, double hi = HUGE_VAL) {
        if (!has(key)) return false;
        return readVector(get(key), at(key), out, lo, hi);
    }

    template <size_t N> bool readVector(const json& v, const std::string& ptr, std::array<double, N>& out, double lo, double hi) {
        if (!v.is_array() || v.size() != N) {
            problems_.add(ptr, place(ptr) + " must be an array of " + std::to_string(N) + " numbers, not " +
                                   (v.is_array() ? "one of " + std::to_string(v.size()) : std::string(typeName(v))));
            return false;
        }
        bool good = true;
        std::array<double, N> tmp{};
        for (size_t i = 0; i < N; ++i) good &= readNumber(v[i], join(ptr, i), tmp[i], lo, hi, false);
        if (good) out = tmp;
        return good;
    }

    bool readNumber(const json& v, const std::string& ptr, double& out, double lo, double hi, bool loExclusive) {
        if (!v.is_number()) {
            problems_.add(ptr, place(ptr) + " must be a number, not " + typeName(v));
            return false;
        }
        double d = v.get<double>();
        if (!std::isfinite(d)) {
            problems_.add(ptr, place(ptr) + " must be finite");
            return false;
        }
        if (d < lo || d > hi || (loExclusive && d == lo)) {
            std::string range = std::isinf(hi)   ? (loExclusive ? "> " : "≥ ") + formatNumber(lo)
                                : std::isinf(lo) ? "≤ " + formatNumber(hi)
                                                 : std::string(loExclusive ? "in (" : "in [") + formatNumber(lo) + ", " + formatNumber(hi) + "]";
            problems_.add(ptr, place(ptr) + " is " + formatNumber(d) + ", must be " + range);
            return false;
        }
        out = d;
        return true;
    }

    static bool readInteger(Problems& problems, const json& v, const std::string& ptr, int& out, int lo, int hi) {
        if (!v.is_number()) {
            problems.add(ptr, place(ptr) + " must be an integer, not " + typeName(v));
            return false;
        }
        if (!isInteger(v)) {
            problems.add(ptr, place(ptr) + " must be an integer, not " + formatNumber(v.get<double>()));
            return false;
        }
        double d = v.get<double>();
        if (d < lo || d > hi) {
            problems.add(ptr, place(ptr) + " is " + formatNumber(d) + ", must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
            return false;
        }
        out = int(d);
        return true;
    }

    template <class E> static bool readEnum(Problems& problems, const json& v, const std::string& ptr, E& out, EnumTable<E> table) {
        if (v.is_string()) {
            for (auto& [name, value] : table) {
                if (v.get<std::string>() == name) {
                    out = value;
                    return true;
                }
            }
            problems.add(ptr, place(ptr) + ": unknown value \"" + v.get<std::string>() + "\" (expected one of: " + enumChoices(table) + ")");
            return false;
        }
        problems.add(ptr, place(ptr) + " must be one of " + enumChoices(table) + ", not " + typeName(v));
        return false;
    }

    Problems& problems() { return problems_; }

private:
    Problems& problems_;
    const json& value_;
    std::string pointer_;
    bool ok_ = false;
};

constexpr double inf = HUGE_VAL;

const EnumTable<ShadingMode> shadingTable = {{"flat", ShadingMode::Flat}, {"gouraud", ShadingMode::Gouraud}, {"phong", ShadingMode::Phong},
                                             {"toon", ShadingMode::Toon}, {"unlit", ShadingMode::Unlit},     {"normals", ShadingMode::Normals}};

void readShading(ObjectReader& r, const char* key, std::optional<ShadingMode>& out) {
    ShadingMode mode{};
    if (r.enumeration(key, mode, shadingTable)) out = mode;
}

// hypot: no overflow for 1e300, no underflow for 1e-300 (a direction that small is still one).
double length(const Vec3& v) {
    return std::hypot(v[0], v[1], v[2]);
}

Vec3 normalized(const Vec3& v) {
    double l = length(v);
    return {v[0] / l, v[1] / l, v[2] / l};
}

Vec3 cross(const Vec3& a, const Vec3& b) {
    return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

// A direction: finite, non-zero, normalised.
bool readDirection(ObjectReader& r, const char* key, Vec3& out) {
    Vec3 v{};
    if (!r.vector(key, v)) return false;
    if (!(length(v) > 0) || !std::isfinite(length(v))) {
        r.problems().add(r.at(key), place(r.at(key)) + " must be a non-zero vector");
        return false;
    }
    out = normalized(v);
    return true;
}

// ---------------------------------------------------------------------------------------------

void readOutput(Problems& p, const json& v, Output& out) {
    ObjectReader r(p, v, "/output", {"width", "height", "samples", "background", "channels", "color_space", "png_compression", "buffers"});
    if (!r.ok()) return;
    bool w = r.integer("width", out.width, 1, Limits::maxImageSide);
    bool h = r.integer("height", out.height, 1, Limits::maxImageSide);
    if ((w || h) && int64_t(out.width) * out.height > int64_t(Limits::maxImagePixels))
        p.add(r.at(h ? "height" : "width"),
              "output: width × height is " + std::to_string(int64_t(out.width) * out.height) + " pixels, at most " + std::to_string(Limits::maxImagePixels) + " allowed");
    if (r.has("samples")) {
        int s = 1;
        if (r.integer("samples", s, 1, 4)) {
            if (s != 1 && s != 4)
                p.add(r.at("samples"), "output/samples is " + std::to_string(s) + ", must be 1 or 4 (llvmpipe's MSAA modes)");
            else
                out.samples = s;
        }
    }
    r.vector("background", out.background, 0, 1);
    if (r.has("channels")) {
        int c = 4;
        if (r.integer("channels", c, 3, 4)) out.channels = c;
    }
    r.enumeration<ColorSpace>("color_space", out.colorSpace, {{"linear", ColorSpace::Linear}, {"srgb", ColorSpace::Srgb}});
    r.enumeration<PngCompression>("png_compression", out.pngCompression,
                                  {{"fast", PngCompression::Fast}, {"default", PngCompression::Default}, {"small", PngCompression::Small}});
    if (r.has("buffers")) {
        const json& list = r.get("buffers");
        const std::string at = r.at("buffers");
        if (!list.is_array()) {
            p.add(at, "output/buffers must be an array, not " + std::string(typeName(list)));
        } else if (list.empty()) {
            p.add(at, "output/buffers is empty; it lists the images to produce, at least one of color, depth, normal, object_id");
        } else {
            std::vector<Buffer> buffers;
            for (size_t i = 0; i < list.size(); ++i) {
                Buffer b = Buffer::Color;
                if (!ObjectReader::readEnum<Buffer>(p, list[i], join(at, i), b,
                                                    {{"color", Buffer::Color}, {"depth", Buffer::Depth}, {"normal", Buffer::Normal}, {"object_id", Buffer::ObjectId}}))
                    continue;
                if (std::find(buffers.begin(), buffers.end(), b) != buffers.end()) {
                    p.add(join(at, i), place(join(at, i)) + ": \"" + bufferName(b) + "\" is already listed (each buffer at most once)");
                    continue;
                }
                buffers.push_back(b);
            }
            if (!buffers.empty()) out.buffers = buffers;
        }
    }
}

void readNearFar(ObjectReader& r, const char* key, std::optional<double>& out) {
    if (!r.has(key)) return;
    const json& v = r.get(key);
    if (v.is_string()) {
        if (v.get<std::string>() == "auto") return;
        r.problems().add(r.at(key), place(r.at(key)) + " must be a number or \"auto\", not \"" + v.get<std::string>() + "\"");
        return;
    }
    double d = 0;
    if (r.readNumber(v, r.at(key), d, -inf, inf, false)) out = d; // any far works: depth is reversed
}

void readCamera(Problems& p, const json& v, const std::string& ptr, Camera& out) {
    if (!v.is_object()) {
        ObjectReader(p, v, ptr, {});
        return;
    }
    // The type decides which keys are allowed, so read it first.
    if (v.contains("type"))
        ObjectReader::readEnum<CameraType>(p, v["type"], join(ptr, "type"), out.type,
                                           {{"perspective", CameraType::Perspective}, {"orthographic", CameraType::Orthographic}});
    bool perspective = out.type == CameraType::Perspective;
    ObjectReader r = perspective ? ObjectReader(p, v, ptr, {"type", "eye", "target", "up", "fov_y", "near", "far"})
                                 : ObjectReader(p, v, ptr, {"type", "eye", "target", "up", "height", "near", "far"});
    const std::string where = place(ptr);
    bool eye = r.vector("eye", out.eye);
    bool target = r.vector("target", out.target);
    r.vector("up", out.up);
    if (perspective)
        r.number("fov_y", out.fovY, 1, 179);
    else
        r.number("height", out.height, Limits::minLength, Limits::maxLength);
    readNearFar(r, "near", out.near);
    readNearFar(r, "far", out.far);

    Vec3 view{out.target[0] - out.eye[0], out.target[1] - out.eye[1], out.target[2] - out.eye[2]};
    if (length(view) == 0) {
        p.add(r.at(target || !eye ? "target" : "eye"), where + ": eye and target are the same point, so there is no view direction");
    } else if (length(out.up) == 0 || length(cross(normalized(view), normalized(out.up))) < 1e-9) {
        p.add(r.at("up"), where + "/up is parallel to the view direction (or zero)");
    }
    if (out.near && out.far && !(*out.near < *out.far))
        p.add(r.at("far"), where + ": far (" + formatNumber(*out.far) + ") must exceed near (" + formatNumber(*out.near) + ")");
    if (perspective && out.near && !(*out.near > 0))
        p.add(r.at("near"), where + "/near is " + formatNumber(*out.near) + ", must be > 0 for a perspective camera");
    if (perspective && out.far && !(*out.far > 0)) p.add(r.at("far"), where + "/far is " + formatNumber(*out.far) + ", must be > 0 for a perspective camera");
}

void readLight(Problems& p, const json& v, const std::string& ptr, Light& out) {
    if (!v.is_object()) {
        ObjectReader(p, v, ptr, {});
        return;
    }
    if (!v.contains("type")) {
        p.add(ptr, place(ptr) + ": missing required key \"type\"");
        return;
    }
    if (!ObjectReader::readEnum<LightType>(
            p, v["type"], join(ptr, "type"), out.type,
            {{"ambient", LightType::Ambient}, {"directional", LightType::Directional}, {"point", LightType::Point}, {"spot", LightType::Spot}}))
        return;
    auto reader = [&]() {
        switch (out.type) {
        case LightType::Ambient:
            return ObjectReader(p, v, ptr, {"type", "color", "ambient", "enabled", "space"});
        case LightType::Directional:
            return ObjectReader(p, v, ptr, {"type", "direction", "color", "ambient", "enabled", "space"});
        case LightType::Point:
            return ObjectReader(p, v, ptr, {"type", "position", "color", "attenuation", "ambient", "enabled", "space"});
        case LightType::Spot:
            return ObjectReader(p, v, ptr, {"type", "position", "direction", "cutoff", "exponent", "color", "attenuation", "ambient", "enabled", "space"});
        }
        return ObjectReader(p, v, ptr, {});
    };
    ObjectReader r = reader();
    r.vector("color", out.color, 0, inf);
    r.vector("ambient", out.ambient, 0, inf);
    r.boolean("enabled", out.enabled);
    bool view = false;
    if (r.enumeration<bool>("space", view, {{"world", false}, {"view", true}})) out.viewSpace = view;
    if (out.type == LightType::Directional || out.type == LightType::Spot) {
        if (r.require("direction")) readDirection(r, "direction", out.direction);
    }
    if (out.type == LightType::Point || out.type == LightType::Spot) {
        if (r.require("position")) r.vector("position", out.position);
        if (r.vector("attenuation", out.attenuation, 0, inf) && out.attenuation[0] + out.attenuation[1] + out.attenuation[2] == 0)
            p.add(r.at("attenuation"), place(r.at("attenuation")) + ": the terms must not all be zero");
    }
    if (out.type == LightType::Spot) {
        if (r.require("cutoff")) r.number("cutoff", out.cutoff, 0, 90);
        r.number("exponent", out.exponent, 0, 1000);
    }
}

void readToon(Problems& p, const json& v, const std::string& ptr, Toon& out) {
    ObjectReader r(p, v, ptr, {"shadow", "threshold", "highlight", "highlight_threshold", "outline", "outline_width"});
    if (!r.ok()) return;
    Vec3 shadow{};
    if (r.vector("shadow", shadow, 0, 1)) out.shadow = shadow;
    r.number("threshold", out.threshold, 0, 1);
    r.vector("highlight", out.highlight, 0, 1);
    r.number("highlight_threshold", out.highlightThreshold, 0, 1);
    r.vector("outline", out.outline, 0, 1);
    r.integer("outline_width", out.outlineWidth, 0, 16);
}

const EnumTable<Wrap> wrapTable = {
    {"repeat", Wrap::Repeat}, {"mirrored_repeat", Wrap::MirroredRepeat}, {"clamp", Wrap::Clamp}, {"clamp_to_border", Wrap::ClampToBorder}};

bool readSize(ObjectReader& r, const char* key, int& width, int& height) {
    if (!r.has(key)) return false;
    const json& v = r.get(key);
    std::string ptr = r.at(key);
    if (!v.is_array() || v.size() != 2) {
        r.problems().add(ptr, place(ptr) + " must be [width, height]");
        return false;
    }
    int w = 0, h = 0;
    bool ok = ObjectReader::readInteger(r.problems(), v[0], join(ptr, size_t(0)), w, 1, Limits::maxTextureSide) &&
              ObjectReader::readInteger(r.problems(), v[1], join(ptr, size_t(1)), h, 1, Limits::maxTextureSide);
    if (ok) width = w, height = h;
    return ok;
}

void readTexture(Problems& p, const json& v, const std::string& ptr, const json* meshes, Texture& out) {
    ObjectReader r(p, v, ptr, {"source", "wrap", "border_color", "filter", "anisotropy"});
    if (!r.ok()) return;
    if (r.require("source")) {
        const json& s = r.get("source");
        std::string sp = r.at("source");
        if (!s.is_object() || s.size() != 1 ||
            !(s.contains("image") || s.contains("texels") || s.contains("checker") || s.contains("uv_grid") || s.contains("embedded"))) {
            ObjectReader check(p, s, sp, {"image", "texels", "checker", "uv_grid", "embedded"});
            if (check.ok()) p.add(sp, place(sp) + " must have exactly one of \"image\", \"texels\", \"checker\", \"uv_grid\", \"embedded\"");
        } else if (s.contains("embedded")) {
            ObjectReader sr(p, s, sp, {"embedded"});
            ObjectReader er(p, sr.get("embedded"), sr.at("embedded"), {"mesh", "material"});
            EmbeddedSource embedded;
            if (er.ok()) {
                if (er.require("mesh") && er.string("mesh", embedded.mesh)) {
                    const json* mesh = meshes && meshes->is_object() && meshes->contains(embedded.mesh) ? &(*meshes)[embedded.mesh] : nullptr;
                    const json* format = mesh && mesh->is_object() && mesh->contains("format") ? &(*mesh)["format"] : nullptr;
                    if (!mesh)
                        p.add(er.at("mesh"), place(er.at("mesh")) + ": no mesh named \"" + embedded.mesh + "\" in meshes");
                    else if (!format || !(*format == "gltf" || *format == "obj"))
                        p.add(er.at("mesh"), place(er.at("mesh")) + ": meshes/" + embedded.mesh + " must be a gltf or obj file (only those carry textures)");
                }
                std::string material;
                if (er.string("material", material)) embedded.material = material;
            }
            out.source = std::move(embedded);
        } else if (s.contains("image")) {
            ObjectReader sr(p, s, sp, {"image"});
            ImageSource image;
            if (sr.string("image", image.dataUri)) {
                const std::string& d = image.dataUri;
                if (d.rfind("data:image/png;base64,", 0) != 0 && d.rfind("data:image/jpeg;base64,", 0) != 0)
                    p.add(sr.at("image"),
                          place(sr.at("image")) + " must be a data:image/png;base64, or data:image/jpeg;base64, URI (no paths or URLs are fetched)");
            }
            out.source = std::move(image);
        } else if (s.contains("texels")) {
            ObjectReader sr(p, s, sp, {"texels"});
            ObjectReader tr(p, sr.get("texels"), sr.at("texels"), {"width", "height", "rgba8"});
            TexelSource texels;
            if (tr.ok()) {
                bool w = tr.require("width") && tr.integer("width", texels.width, 1, Limits::maxTextureSide);
                bool h = tr.require("height") && tr.integer("height", texels.height, 1, Limits::maxTextureSide);
                if (tr.require("rgba8") && w && h) {
                    const json& a = tr.get("rgba8");
                    size_t expected = size_t(texels.width) * texels.height * 4;
                    if (!a.is_array() || a.size() != expected) {
                        p.add(tr.at("rgba8"), place(tr.at("rgba8")) + " must hold 4·width·height = " + std::to_string(expected) + " integers" +
                                                  (a.is_array() ? ", not " + std::to_string(a.size()) : ""));
                    } else {
                        texels.rgba8.resize(expected);
                        int bad = 0;
                        for (size_t i = 0; i < expected && bad < 10; ++i) {
                            int value = 0;
                            if (!ObjectReader::readInteger(p, a[i], join(tr.at("rgba8"), i), value, 0, 255)) ++bad;
                            texels.rgba8[i] = uint8_t(value);
                        }
                    }
                }
            }
            out.source = std::move(texels);
        } else if (s.contains("checker")) {
            ObjectReader sr(p, s, sp, {"checker"});
            ObjectReader cr(p, sr.get("checker"), sr.at("checker"), {"size", "cells", "colors"});
            CheckerSource checker;
            if (cr.ok()) {
                readSize(cr, "size", checker.width, checker.height);
                readSize(cr, "cells", checker.cellsX, checker.cellsY);
                if (cr.has("colors")) {
                    const json& c = cr.get("colors");
                    if (!c.is_array() || c.size() != 2)
                        p.add(cr.at("colors"), place(cr.at("colors")) + " must be two colours");
                    else
                        cr.readVector(c[0], join(cr.at("colors"), size_t(0)), checker.color0, 0, 1),
                            cr.readVector(c[1], join(cr.at("colors"), size_t(1)), checker.color1, 0, 1);
                }
            }
            out.source = checker;
        } else {
            ObjectReader sr(p, s, sp, {"uv_grid"});
            ObjectReader gr(p, sr.get("uv_grid"), sr.at("uv_grid"), {"size"});
            UvGridSource grid;
            if (gr.ok()) readSize(gr, "size", grid.width, grid.height);
            out.source = grid;
        }
    }
    if (r.has("wrap")) {
        const json& w = r.get("wrap");
        if (w.is_object()) {
            ObjectReader wr(p, w, r.at("wrap"), {"s", "t"});
            wr.enumeration<Wrap>("s", out.wrapS, wrapTable);
            wr.enumeration<Wrap>("t", out.wrapT, wrapTable);
        } else if (ObjectReader::readEnum<Wrap>(p, w, r.at("wrap"), out.wrapS, wrapTable)) {
            out.wrapT = out.wrapS;
        }
    }
    r.vector("border_color", out.borderColor, 0, 1);
    r.enumeration<Filter>("filter", out.filter, {{"nearest", Filter::Nearest}, {"linear", Filter::Linear}, {"trilinear", Filter::Trilinear}});
    r.number("anisotropy", out.anisotropy, 1, 16);
}

void readMaterial(Problems& p, const json& v, const std::string& ptr, const json* textures, Material& out) {
    ObjectReader r(p, v, ptr, {"diffuse", "ambient", "specular", "shininess", "emission", "texture", "combine", "blend_color", "vertex_colors", "toon"});
    if (!r.ok()) return;
    r.vector("diffuse", out.diffuse, 0, 1);
    Vec3 ambient{};
    if (r.vector("ambient", ambient, 0, 1)) out.ambient = ambient;
    r.vector("specular", out.specular, 0, 1);
    r.number("shininess", out.shininess, 0, 1000);
    r.vector("emission", out.emission, 0, 1);
    std::string texture;
    if (r.string("texture", texture)) {
        if (!textures || !textures->is_object() || !textures->contains(texture))
            p.add(r.at("texture"), place(r.at("texture")) + ": no texture named \"" + texture + "\" in textures");
        out.texture = texture;
    }
    r.enumeration<Combine>("combine", out.combine,
                           {{"modulate", Combine::Modulate}, {"replace", Combine::Replace}, {"blend", Combine::Blend}, {"decal", Combine::Decal}});
    r.vector("blend_color", out.blendColor, 0, 1);
    r.enumeration<VertexColors>("vertex_colors", out.vertexColors, {{"multiply", VertexColors::Multiply}, {"ignore", VertexColors::Ignore}});
    if (r.has("toon")) readToon(p, r.get("toon"), r.at("toon"), out.toon);
}

// Reads a flat array of numbers whose length is a multiple of `group`; reports the first bad entries.
template <class T> bool readFloats(ObjectReader& r, const char* key, size_t group, size_t maxCount, std::vector<T>& out) {
    const json& v = r.get(key);
    std::string ptr = r.at(key);
    if (!v.is_array()) {
        r.problems().add(ptr, place(ptr) + " must be an array of numbers, not " + typeName(v));
        return false;
    }
    if (v.size() > maxCount) {
        r.problems().add(ptr, place(ptr) + " has " + std::to_string(v.size()) + " numbers, at most " + std::to_string(maxCount) + " allowed");
        return false;
    }
    if (v.size() % group != 0) {
        r.problems().add(ptr, place(ptr) + " has " + std::to_string(v.size()) + " numbers, not a multiple of " + std::to_string(group));
        return false;
    }
    out.resize(v.size());
    int bad = 0;
    for (size_t i = 0; i < v.size() && bad < 10; ++i) {
        const json& x = v[i];
        if (!x.is_number()) {
            r.problems().add(join(ptr, i), place(join(ptr, i)) + " must be a number, not " + typeName(x));
            ++bad;
            continue;
        }
        double d = x.get<double>();
        if (!std::isfinite(d) || std::fabs(d) > 3.0e38) {
            r.problems().add(join(ptr, i), place(join(ptr, i)) + " is " + formatNumber(d) + ", outside the range of a float");
            ++bad;
            continue;
        }
        out[i] = T(d);
    }
    return bad == 0;
}

void readInlineMesh(ObjectReader& r, InlineMesh& out) {
    Problems& p = r.problems();
    if (!r.require("positions")) return;
    if (!readFloats(r, "positions", 3, Limits::maxVertices * 3, out.positions)) return;
    for (size_t i = 0; i < out.positions.size(); ++i)
        if (std::fabs(out.positions[i]) > Limits::maxLength) {
            std::string at = join(r.at("positions"), std::to_string(i));
            p.add(at, place(at) + " is " + formatNumber(out.positions[i]) + ", beyond ±1e30 (the GPU renders in float)");
            return;
        }
    size_t count = out.positions.size() / 3;
    if (count == 0) {
        p.add(r.at("positions"), place(r.at("positions")) + " is empty: a mesh needs at least one triangle");
        return;
    }
    if (r.has("indices")) {
        const json& v = r.get("indices");
        std::string ptr = r.at("indices");
        if (!v.is_array()) {
            p.add(ptr, place(ptr) + " must be an array of integers, not " + typeName(v));
        } else if (v.size() > Limits::maxIndices) {
            p.add(ptr, place(ptr) + " has " + std::to_string(v.size()) + " entries, at most " + std::to_string(Limits::maxIndices) + " allowed");
        } else if (v.size() % 3 != 0 || v.empty()) {
            p.add(ptr, place(ptr) + " has " + std::to_string(v.size()) + " entries, must be a non-zero multiple of 3 (triangles)");
        } else {
            out.indices.resize(v.size());
            int bad = 0;
            for (size_t i = 0; i < v.size() && bad < 10; ++i) {
                const json& x = v[i];
                std::string at = join(ptr, i);
                if (!x.is_number() || !isInteger(x) || x.get<double>() < 0) {
                    p.add(at, place(at) + " must be a non-negative integer");
                    ++bad;
                } else if (x.get<double>() >= double(count)) {
                    p.add(at, place(ptr) + ": index " + formatNumber(x.get<double>()) + " out of range (vertex count " + std::to_string(count) + ")");
                    ++bad;
                } else {
                    out.indices[i] = uint32_t(x.get<double>());
                }
            }
        }
    } else if (count % 3 != 0) {
        p.add(r.at("positions"),
              place(r.at("positions")) + ": without indices the vertex count must be a multiple of 3 (a triangle list), not " + std::to_string(count));
    }
    if (r.has("normals") && readFloats(r, "normals", 3, Limits::maxVertices * 3, out.normals)) {
        if (out.normals.size() != out.positions.size()) {
            p.add(r.at("normals"),
                  place(r.at("normals")) + " has " + std::to_string(out.normals.size() / 3) + " normals for " + std::to_string(count) + " vertices");
        } else {
            int bad = 0;
            for (size_t i = 0; i < count && bad < 10; ++i) {
                Vec3 n{out.normals[3 * i], out.normals[3 * i + 1], out.normals[3 * i + 2]};
                double l = length(n);
                if (!(l > 1e-30) || !std::isfinite(l)) {
                    p.add(join(r.at("normals"), 3 * i), place(r.at("normals")) + ": normal " + std::to_string(i) + " is zero");
                    ++bad;
                    continue;
                }
                for (int k = 0; k < 3; ++k) out.normals[3 * i + k] = float(n[k] / l);
            }
        }
    }
    if (r.has("uvs") && readFloats(r, "uvs", 2, Limits::maxVertices * 2, out.uvs) && out.uvs.size() / 2 != count)
        p.add(r.at("uvs"), place(r.at("uvs")) + " has " + std::to_string(out.uvs.size() / 2) + " uv pairs for " + std::to_string(count) + " vertices");
    if (r.has("colors")) {
        std::vector<float> colors;
        if (readFloats(r, "colors", 1, Limits::maxVertices * 4, colors)) {
            size_t components = colors.size() == 3 * count ? 3 : colors.size() == 4 * count ? 4 : 0;
            if (components == 0) {
                p.add(r.at("colors"), place(r.at("colors")) + " has " + std::to_string(colors.size()) + " numbers; RGB or RGBA for " + std::to_string(count) +
                                          " vertices needs " + std::to_string(3 * count) + " or " + std::to_string(4 * count));
            } else {
                auto bad = std::find_if(colors.begin(), colors.end(), [](float c) { return c < 0 || c > 1; });
                if (bad != colors.end()) {
                    size_t i = size_t(bad - colors.begin());
                    p.add(join(r.at("colors"), i), place(join(r.at("colors"), i)) + " is " + formatNumber(*bad) + ", must be in [0, 1]");
                } else {
                    out.colors.resize(4 * count);
                    for (size_t i = 0; i < count; ++i)
                        for (size_t k = 0; k < 4; ++k) out.colors[4 * i + k] = k < components ? colors[components * i + k] : 1.0f;
                }
            }
        }
    }
}

void readPrimitive(Problems& p, const json& v, const std::string& ptr, Primitive& out) {
    if (!ObjectReader::readEnum<PrimitiveKind>(p, v["primitive"], join(ptr, "primitive"), out.kind,
                                               {{"sphere", PrimitiveKind::Sphere},
                                                {"cylinder", PrimitiveKind::Cylinder},
                                                {"cone", PrimitiveKind::Cone},
                                                {"cube", PrimitiveKind::Cube},
                                                {"plane", PrimitiveKind::Plane},
                                                {"torus", PrimitiveKind::Torus},
                                                {"house", PrimitiveKind::House}}))
        return;
    auto reader = [&]() {
        switch (out.kind) {
        case PrimitiveKind::Sphere:
            return ObjectReader(p, v, ptr, {"primitive", "radius", "slices", "stacks", "compute_normals", "normal_weighting", "crease_angle"});
        case PrimitiveKind::Cylinder:
        case PrimitiveKind::Cone:
            return ObjectReader(p, v, ptr, {"primitive", "radius", "height", "slices", "caps", "compute_normals", "normal_weighting", "crease_angle"});
        case PrimitiveKind::Cube:
            return ObjectReader(p, v, ptr, {"primitive", "size", "compute_normals", "normal_weighting", "crease_angle"});
        case PrimitiveKind::Plane:
            return ObjectReader(p, v, ptr, {"primitive", "size", "subdivisions", "compute_normals", "normal_weighting", "crease_angle"});
        case PrimitiveKind::Torus:
            return ObjectReader(p, v, ptr, {"primitive", "radius", "tube", "slices", "stacks", "compute_normals", "normal_weighting", "crease_angle"});
        case PrimitiveKind::House:
            return ObjectReader(p, v, ptr, {"primitive", "compute_normals", "normal_weighting", "crease_angle"});
        }
        return ObjectReader(p, v, ptr, {});
    };
    ObjectReader r = reader();
    for (auto [key, length] : {std::pair{"radius", &out.radius}, {"height", &out.height}, {"size", &out.size}, {"tube", &out.tube}})
        r.number(key, *length, Limits::minLength, Limits::maxLength);
    r.integer("slices", out.slices, 3, Limits::maxSlices);
    r.integer("stacks", out.stacks, out.kind == PrimitiveKind::Torus ? 3 : 2, Limits::maxStacks);
    r.integer("subdivisions", out.subdivisions, 1, Limits::maxSubdivisions);
    r.boolean("caps", out.caps);
}

void readMesh(Problems& p, const json& v, const std::string& ptr, Mesh& out) {
    if (!v.is_object()) {
        ObjectReader(p, v, ptr, {});
        return;
    }
    if (v.contains("primitive")) {
        Primitive prim;
        readPrimitive(p, v, ptr, prim);
        out.source = prim;
    } else if (v.contains("format") || v.contains("data")) {
        ObjectReader r(p, v, ptr, {"format", "data", "files", "compute_normals", "normal_weighting", "crease_angle"});
        MeshFile file;
        // The file's content is read and checked when the scene is rendered (renderer/MeshImport).
        if (r.require("format"))
            r.enumeration<MeshFileFormat>(
                "format", file.format,
                {{"obj", MeshFileFormat::Obj}, {"gltf", MeshFileFormat::Gltf}, {"ply", MeshFileFormat::Ply}, {"stl", MeshFileFormat::Stl}});
        if (r.require("data")) r.string("data", file.data);
        if (r.has("files")) {
            const json& files = r.get("files");
            if (file.format != MeshFileFormat::Obj) {
                p.add(r.at("files"), place(r.at("files")) + " is for obj files only (a .glb embeds its buffers and images)");
            } else if (!files.is_object()) {
                p.add(r.at("files"), place(r.at("files")) + " must be an object of file names to contents, not " + std::string(typeName(files)));
            } else if (files.size() > size_t(Limits::maxMeshFiles)) {
                p.add(r.at("files"),
                      place(r.at("files")) + ": " + std::to_string(files.size()) + " files, at most " + std::to_string(Limits::maxMeshFiles) + " allowed");
            } else {
                for (auto& [name, content] : files.items()) {
                    std::string at = join(r.at("files"), name);
                    if (name.empty())
                        p.add(at, place(at) + ": a file name must not be empty");
                    else if (!content.is_string())
                        p.add(at, place(at) + " must be a string (a data URI or the file's text), not " + std::string(typeName(content)));
                    else
                        file.files[name] = content.get<std::string>();
                }
            }
        }
        out.source = std::move(file);
    } else {
        ObjectReader r(p, v, ptr, {"positions", "indices", "normals", "uvs", "colors", "compute_normals", "normal_weighting", "crease_angle"});
        InlineMesh mesh;
        readInlineMesh(r, mesh);
        out.source = std::move(mesh);
    }
    // The keys every kind of mesh shares; unknown keys were reported above.
    ObjectReader shared(p, json::object(), ptr, {});
    if (v.contains("compute_normals")) {
        const json& c = v["compute_normals"];
        if (!c.is_boolean())
            p.add(join(ptr, "compute_normals"), place(join(ptr, "compute_normals")) + " must be true or false, not " + typeName(c));
        else
            out.computeNormals = c.get<bool>();
    }
    if (v.contains("normal_weighting"))
        ObjectReader::readEnum<NormalWeighting>(p, v["normal_weighting"], join(ptr, "normal_weighting"), out.normalWeighting,
                                                {{"uniform", NormalWeighting::Uniform}, {"area", NormalWeighting::Area}, {"angle", NormalWeighting::Angle}});
    if (v.contains("crease_angle")) shared.readNumber(v["crease_angle"], join(ptr, "crease_angle"), out.creaseAngle, 0, 180, false);
}

Mat4 multiply(const Mat4& a, const Mat4& b) {
    Mat4 c{};
    for (int col = 0; col < 4; ++col)
        for (int row = 0; row < 4; ++row) {
            double s = 0;
            for (int k = 0; k < 4; ++k) s += a[k * 4 + row] * b[col * 4 + k];
            c[col * 4 + row] = s;
        }
    return c;
}

double determinant3(const Mat4& m) {
    return m[0] * (m[5] * m[10] - m[9] * m[6]) - m[4] * (m[1] * m[10] - m[9] * m[2]) + m[8] * (m[1] * m[6] - m[5] * m[2]);
}

// The problem with a matrix's 3×3 part, if any: a column outside the float range, or singular,
// judged on unit columns (diag(1e-20) has determinant 1e-60 and is fine; dependent columns are not).
std::string matrixProblem(const Mat4& m) {
    Mat4 unit = m;
    for (int c = 0; c < 3; ++c) {
        double l = std::hypot(m[c * 4], m[c * 4 + 1], m[c * 4 + 2]);
        if (l > 0 && (l < Limits::minLength || l > Limits::maxLength))
            return "column " + std::to_string(c) + " has length " + formatNumber(l) + ", beyond 1e-30..1e30 (the GPU renders in float)";
        for (int k = 0; k < 3; ++k) unit[c * 4 + k] = l > 0 ? m[c * 4 + k] / l : 0;
    }
    if (std::hypot(m[12], m[13], m[14]) > Limits::maxLength) return "its translation is beyond 1e30 (the GPU renders in float)";
    if (!(std::fabs(determinant3(unit)) > 0)) return "the matrix is singular (determinant " + formatNumber(determinant3(m)) + ")";
    return "";
}

Mat4 rotation(const Vec3& axis, double degrees) {
    double a = degrees * M_PI / 180.0, c = std::cos(a), s = std::sin(a), t = 1 - c;
    double x = axis[0], y = axis[1], z = axis[2];
    // glRotate, column-major
    return {t * x * x + c,
            t * x * y + s * z,
            t * x * z - s * y,
            0,
            t * x * y - s * z,
            t * y * y + c,
            t * y * z + s * x,
            0,
            t * x * z + s * y,
            t * y * z - s * x,
            t * z * z + c,
            0,
            0,
            0,
            0,
            1};
}

Mat4 rotationFromQuaternion(const Vec4& q) {
    double x = q[0], y = q[1], z = q[2], w = q[3];
    return {1 - 2 * (y * y + z * z),
            2 * (x * y + z * w),
            2 * (x * z - y * w),
            0,
            2 * (x * y - z * w),
            1 - 2 * (x * x + z * z),
            2 * (y * z + x * w),
            0,
            2 * (x * z + y * w),
            2 * (y * z - x * w),
            1 - 2 * (x * x + y * y),
            0,
            0,
            0,
            0,
            1};
}

void readTransform(Problems& p, const json& v, const std::string& ptr, Mat4& out) {
    ObjectReader r(p, v, ptr, {"matrix", "translate", "rotate", "scale"});
    if (!r.ok()) return;
    if (r.has("matrix")) {
        for (const char* other : {"translate", "rotate", "scale"})
            if (r.has(other)) p.add(r.at(other), place(ptr) + ": \"matrix\" cannot be combined with \"" + other + "\"");
        Mat4 m{};
        if (!r.vector("matrix", m)) return;
        if (m[3] != 0 || m[7] != 0 || m[11] != 0 || m[15] != 1) {
            p.add(r.at("matrix"), place(r.at("matrix")) + ": the last row (entries 3, 7, 11, 15) must be 0, 0, 0, 1");
            return;
        }
        if (std::string problem = matrixProblem(m); !problem.empty()) {
            p.add(r.at("matrix"), place(r.at("matrix")) + ": " + problem);
            return;
        }
        out = m;
        return;
    }
    Mat4 t{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    Mat4 rot = t, s = t;
    Vec3 translate{};
    if (r.vector("translate", translate)) t[12] = translate[0], t[13] = translate[1], t[14] = translate[2];
    if (r.has("rotate")) {
        const json& rv = r.get("rotate");
        std::string rp = r.at("rotate");
        if (rv.is_object() && rv.contains("quaternion")) {
            ObjectReader rr(p, rv, rp, {"quaternion"});
            Vec4 q{};
            if (rr.vector("quaternion", q)) {
                // Scaled by its largest entry first, so that neither 1e-300 nor 1e300 loses it.
                double big = std::max({std::fabs(q[0]), std::fabs(q[1]), std::fabs(q[2]), std::fabs(q[3])});
                for (double& e : q) e = big > 0 ? e / big : 0;
                double l = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
                if (!(l > 0))
                    p.add(rr.at("quaternion"), place(rr.at("quaternion")) + " must be non-zero");
                else
                    rot = rotationFromQuaternion({q[0] / l, q[1] / l, q[2] / l, q[3] / l});
            }
        } else {
            ObjectReader rr(p, rv, rp, {"axis", "angle"});
            Vec3 axis{0, 1, 0};
            double angle = 0;
            bool a = rr.require("axis") && readDirection(rr, "axis", axis);
            bool g = rr.require("angle") && rr.number("angle", angle, -inf, inf);
            if (a && g) rot = rotation(axis, angle);
        }
    }
    if (r.has("scale")) {
        const json& sv = r.get("scale");
        Vec3 scale{1, 1, 1};
        bool good = false;
        if (sv.is_number()) {
            double k = 1;
            good = r.number("scale", k, -inf, inf);
            scale = {k, k, k};
        } else {
            good = r.vector("scale", scale);
        }
        auto outside = [](double k) { return !(std::fabs(k) >= Limits::minLength && std::fabs(k) <= Limits::maxLength); };
        if (good && (scale[0] == 0 || scale[1] == 0 || scale[2] == 0))
            p.add(r.at("scale"), place(r.at("scale")) + " must be non-zero on every axis");
        else if (good && (outside(scale[0]) || outside(scale[1]) || outside(scale[2])))
            p.add(r.at("scale"), place(r.at("scale")) + " must lie within 1e-30..1e30 in magnitude on every axis (the GPU renders in float)");
        else if (good)
            s[0] = scale[0], s[5] = scale[1], s[10] = scale[2];
    }
    out = multiply(t, multiply(rot, s));
}

void readUvMapping(Problems& p, const json& v, const std::string& ptr, UvMapping& out) {
    ObjectReader r(p, v, ptr, {"type", "axis", "center", "evaluate", "scale", "offset"});
    if (!r.ok()) return;
    out.typeGiven = r.enumeration<UvMappingType>("type", out.type,
                                                 {{"given", UvMappingType::Given},
                                                  {"planar", UvMappingType::Planar},
                                                  {"cylindrical", UvMappingType::Cylindrical},
                                                  {"spherical", UvMappingType::Spherical},
                                                  {"box", UvMappingType::Box}});
    r.enumeration<Axis>("axis", out.axis, {{"x", Axis::X}, {"y", Axis::Y}, {"z", Axis::Z}});
    if (r.has("center")) {
        if (r.get("center").is_array()) {
            if (r.vector("center", out.centerPoint)) out.center = MappingCenter::Point;
        } else {
            r.enumeration<MappingCenter>("center", out.center, {{"bbox", MappingCenter::Bbox}, {"centroid", MappingCenter::Centroid}});
        }
    }
    r.enumeration<bool>("evaluate", out.perVertex, {{"fragment", false}, {"vertex", true}});
    r.vector("scale", out.scale);
    r.vector("offset", out.offset);
}

// An object's or a view's name (SCENE-FORMAT.md, objects): 1..64 characters of A-Z a-z 0-9 _ . -
bool validName(const std::string& s) {
    if (s.empty() || s.size() > 64) return false;
    for (unsigned char c : s)
        if (!std::isalnum(c) && c != '_' && c != '.' && c != '-') return false;
    return true;
}

// A `name` (of an object or a view): read and checked; nullopt when absent or invalid (reported).
std::optional<std::string> readName(Problems& p, ObjectReader& r) {
    std::string name;
    if (!r.string("name", name)) return std::nullopt;
    if (validName(name)) return name;
    p.add(r.at("name"), place(r.at("name")) + " must be 1 to 64 characters from A-Z a-z 0-9 _ . - (it is " + std::to_string(name.size()) + " bytes)");
    return std::nullopt;
}

// Names are unique within their collection ("objects", "views"): the second use is the problem.
void checkUnique(Problems& p, std::unordered_map<std::string, size_t>& named, const std::string& name, const char* collection, size_t index) {
    auto [first, inserted] = named.emplace(name, index);
    if (inserted) return;
    std::string pointer = join(std::string("/") + collection, index) + "/name";
    p.add(pointer, place(pointer) + ": \"" + name + "\" is already the name of " + collection + "/" + std::to_string(first->second) + " (" +
                       (std::string(collection) == "views" ? "view" : "object") + " names are unique)");
}

// views (format 1.1): 1..64, each a unique name and a camera.
void readViews(Problems& p, const json& v, std::vector<View>& out) {
    if (!v.is_array()) {
        p.add("/views", "views must be an array, not " + std::string(typeName(v)));
        return;
    }
    if (v.empty() || v.size() > Limits::maxViews) {
        p.add(v.empty() ? "/views" : join("/views", Limits::maxViews),
              "views: " + std::to_string(v.size()) + " views, from 1 to " + std::to_string(Limits::maxViews) + " allowed");
        return;
    }
    std::unordered_map<std::string, size_t> named;
    for (size_t i = 0; i < v.size(); ++i) {
        const std::string ptr = join("/views", i);
        ObjectReader r(p, v[i], ptr, {"name", "camera"});
        if (!r.ok()) continue;
        View view;
        if (r.require("name"))
            if (auto name = readName(p, r)) {
                view.name = *name;
                checkUnique(p, named, view.name, "views", i);
            }
        if (r.require("camera")) readCamera(p, r.get("camera"), r.at("camera"), view.camera);
        out.push_back(std::move(view));
    }
}

void readObject(Problems& p, const json& v, const std::string& ptr, const Scene& scene, Object& out) {
    ObjectReader r(p, v, ptr, {"name", "mesh", "material", "transform", "shading", "uv_mapping", "cull", "visible"});
    if (!r.ok()) return;
    out.name = readName(p, r);
    if (r.require("mesh") && r.string("mesh", out.mesh) && !scene.meshes.count(out.mesh))
        p.add(r.at("mesh"), place(r.at("mesh")) + ": no mesh named \"" + out.mesh + "\" in meshes");
    std::string material;
    if (r.string("material", material)) {
        if (!scene.materials.count(material)) p.add(r.at("material"), place(r.at("material")) + ": no material named \"" + material + "\" in materials");
        out.material = material;
    }
    if (r.has("transform")) readTransform(p, r.get("transform"), r.at("transform"), out.transform);
    readShading(r, "shading", out.shading);
    if (r.has("uv_mapping")) {
        UvMapping mapping;
        readUvMapping(p, r.get("uv_mapping"), r.at("uv_mapping"), mapping);
        out.uvMapping = mapping;
    }
    out.cullGiven = r.has("cull");
    r.enumeration<Cull>("cull", out.cull, {{"none", Cull::None}, {"back", Cull::Back}, {"front", Cull::Front}});
    r.boolean("visible", out.visible);
}

std::vector<Light> defaultLights() {
    Light ambient;
    ambient.type = LightType::Ambient;
    ambient.color = {0.1, 0.1, 0.1};
    Light point;
    point.type = LightType::Point;
    point.position = {3, 3, 5};
    return {ambient, point};
}

// Where a pointer's value sits in the document, as the member/element index at each level, so that
// problems can be listed in document order (a parent, as for a missing key, before its children).
std::vector<size_t> documentPosition(const json& doc, const std::string& pointer) {
    std::vector<size_t> position;
    const json* node = &doc;
    size_t start = 1;
    while (start <= pointer.size() && !pointer.empty()) {
        size_t end = pointer.find('/', start);
        std::string token = pointer.substr(start, end == std::string::npos ? std::string::npos : end - start);
        std::string key;
        for (size_t i = 0; i < token.size(); ++i) {
            if (token[i] == '~' && i + 1 < token.size())
                key += token[++i] == '0' ? '~' : '/';
            else
                key += token[i];
        }
        size_t index = SIZE_MAX;
        const json* next = nullptr;
        if (node->is_object()) {
            size_t i = 0;
            for (auto it = node->begin(); it != node->end(); ++it, ++i)
                if (it.key() == key) {
                    index = i;
                    next = &*it;
                    break;
                }
        } else if (node->is_array()) {
            char* endp = nullptr;
            unsigned long long i = std::strtoull(key.c_str(), &endp, 10);
            if (!key.empty() && *endp == '\0' && i < node->size()) index = size_t(i), next = &(*node)[size_t(i)];
        }
        position.push_back(index);
        if (!next) break;
        node = next;
        if (end == std::string::npos) break;
        start = end + 1;
    }
    return position;
}

// The problems sorted by where their pointers lead in the document (stable for equal places).
std::vector<Problem> inDocumentOrder(const json& doc, std::vector<Problem> problems) {
    std::vector<std::pair<std::vector<size_t>, Problem>> ordered;
    for (Problem& problem : problems) ordered.emplace_back(documentPosition(doc, problem.pointer), std::move(problem));
    std::stable_sort(ordered.begin(), ordered.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    problems.clear();
    for (auto& [_, problem] : ordered) problems.push_back(std::move(problem));
    return problems;
}

// A scene from its parsed JSON: every problem, in document order, or the scene.
ParseResult parseSceneDocument(const json& doc) {
    ParseResult result;
    Problems p;
    Scene scene;
    ObjectReader top(p, doc, "",
                     {"version", "output", "camera", "views", "shading", "specular_model", "separate_specular", "lights", "materials", "textures", "meshes",
                      "objects"});
    if (top.ok()) {
        if (top.require("version")) {
            // 1.1 names the format with its additions (views, buffers); both read the same.
            const json& given = top.get("version");
            int version = 0;
            if (!(given.is_number_float() && given.get<double>() == 1.1) && top.integer("version", version, 1, 1)) scene.version = version;
        }
        if (top.has("output")) readOutput(p, top.get("output"), scene.output);
        if (top.has("camera")) readCamera(p, top.get("camera"), "/camera", scene.camera);
        if (top.has("views")) {
            readViews(p, top.get("views"), scene.views);
            if (top.has("camera"))
                p.add("/camera", "camera: a scene with views gives each view its camera (views/N/camera), so the top-level camera is not allowed");
        }
        std::optional<ShadingMode> shading;
        readShading(top, "shading", shading);
        if (shading) scene.shading = *shading;
        top.enumeration<SpecularModel>("specular_model", scene.specularModel, {{"phong", SpecularModel::Phong}, {"blinn", SpecularModel::Blinn}});
        top.boolean("separate_specular", scene.separateSpecular);

        if (!top.has("lights")) {
            scene.lights = defaultLights();
        } else if (!top.get("lights").is_array()) {
            p.add("/lights", "lights must be an array, not " + std::string(typeName(top.get("lights"))));
        } else {
            const json& lights = top.get("lights");
            if (lights.size() > size_t(Limits::maxLights))
                p.add(join("/lights", size_t(Limits::maxLights)), "lights: " + std::to_string(lights.size()) + " lights, at most 16 allowed");
            for (size_t i = 0; i < lights.size() && i < size_t(Limits::maxLights); ++i) {
                Light light;
                readLight(p, lights[i], join("/lights", i), light);
                scene.lights.push_back(light);
            }
        }

        const json* textures = top.has("textures") ? &top.get("textures") : nullptr;
        if (textures) {
            if (!textures->is_object()) {
                p.add("/textures", "textures must be an object, not " + std::string(typeName(*textures)));
            } else {
                if (textures->size() > size_t(Limits::maxTextures))
                    p.add("/textures", "textures: " + std::to_string(textures->size()) + " textures, at most 16 allowed");
                const json* meshes = top.has("meshes") ? &top.get("meshes") : nullptr;
                for (auto& [name, value] : textures->items()) readTexture(p, value, join("/textures", name), meshes, scene.textures[name]);
            }
        }

        if (top.has("materials")) {
            const json& materials = top.get("materials");
            if (!materials.is_object())
                p.add("/materials", "materials must be an object, not " + std::string(typeName(materials)));
            else
                for (auto& [name, value] : materials.items()) readMaterial(p, value, join("/materials", name), textures, scene.materials[name]);
        }

        if (top.require("meshes")) {
            const json& meshes = top.get("meshes");
            if (!meshes.is_object())
                p.add("/meshes", "meshes must be an object, not " + std::string(typeName(meshes)));
            else
                for (auto& [name, value] : meshes.items()) readMesh(p, value, join("/meshes", name), scene.meshes[name]);
        }

        if (top.require("objects")) {
            const json& objects = top.get("objects");
            if (!objects.is_array()) {
                p.add("/objects", "objects must be an array, not " + std::string(typeName(objects)));
            } else if (objects.size() > Limits::maxObjects) {
                p.add(join("/objects", Limits::maxObjects), "objects: " + std::to_string(objects.size()) + " objects, at most 100000 allowed");
            } else {
                scene.objects.resize(objects.size());
                std::unordered_map<std::string, size_t> named; // name → the first object carrying it
                for (size_t i = 0; i < objects.size(); ++i) {
                    readObject(p, objects[i], join("/objects", i), scene, scene.objects[i]);
                    if (const auto& name = scene.objects[i].name) checkUnique(p, named, *name, "objects", i);
                }
            }
        }
    }
    if (p.empty() && scene.output.wants(Buffer::ObjectId) && scene.objects.size() > Limits::maxObjectIds)
        p.add("/output/buffers", "output/buffers asks for object_id, a 16-bit image, but the scene has " + std::to_string(scene.objects.size()) +
                                     " objects; it can tell at most " + std::to_string(Limits::maxObjectIds) + " apart");
    // The meshes the objects use must fit in memory: a budget on their triangles, summed once
    // per mesh (objects share a mesh's buffers).
    if (p.empty()) {
        size_t triangles = 0;
        std::set<std::string> counted;
        for (const Object& object : scene.objects) {
            if (!object.visible || !counted.insert(object.mesh).second) continue;
            triangles += triangleCountOf(scene.meshes.at(object.mesh));
        }
        if (triangles > Limits::maxSceneTriangles)
            p.add("/meshes", "meshes: the visible objects use " + std::to_string(triangles) + " triangles, at most " +
                                 std::to_string(Limits::maxSceneTriangles) + " allowed");
    }
    if (!p.empty()) {
        result.status = 422;
        result.problems = inDocumentOrder(doc, std::move(p.list()));
        return result;
    }
    result.scene = std::move(scene);
    return result;
}

ParseResult syntaxFailure(const JsonSyntaxError& syntax) {
    ParseResult result;
    result.status = 400;
    result.problems.push_back({"", syntax.detail + " (at byte " + std::to_string(syntax.offset) + ")"});
    result.byteOffset = syntax.offset;
    return result;
}

} // namespace

std::optional<Problem> overParseBudget(std::string_view body, const ParseBudget& budget) {
    if (budget.maxValues == SIZE_MAX) return std::nullopt;
    return overParseBudget(countJsonValues(body), budget, false);
}

std::optional<Problem> overParseBudget(const ValueCount& count, const ParseBudget& budget, bool partial) {
    if (count.total <= budget.maxValues) return std::nullopt;
    std::string pointer = count.biggest > 0 ? "/" + escapePointerToken(count.biggestKey) : "";
    std::string where = count.biggest > 0 ? " (" + std::to_string(count.biggest) + " of them under " + pointer + ")" : "";
    return Problem{pointer, std::string(partial ? "the document holds at least " : "the document holds ") + std::to_string(count.total) + " JSON values" +
                                where + (partial ? ", counted as it arrived" : "") + "; a request may hold at most " + std::to_string(budget.maxValues) +
                                " (the memory budget per render, --max-scene-memory, at " + std::to_string(bytesPerJsonValue) + " bytes a value)"};
}

ParseResult parseScene(std::string_view body, const ParseBudget& budget) {
    if (auto problem = overParseBudget(body, budget)) {
        ParseResult result;
        result.status = 422;
        result.overBudget = true;
        result.problems.push_back(std::move(*problem));
        return result;
    }
    auto parsed = parseJson(body);
    if (auto* syntax = std::get_if<JsonSyntaxError>(&parsed)) return syntaxFailure(*syntax);
    return parseSceneDocument(std::get<json>(parsed));
}

CompareParseResult parseCompareRequest(std::string_view body, const ParseBudget& budget) {
    CompareParseResult result;
    if (auto problem = overParseBudget(body, budget)) {
        result.status = 422;
        result.overBudget = true;
        result.problems.push_back(std::move(*problem));
        return result;
    }
    auto parsed = parseJson(body);
    if (auto* syntax = std::get_if<JsonSyntaxError>(&parsed)) {
        ParseResult failure = syntaxFailure(*syntax);
        result.status = 400;
        result.problems = failure.problems;
        result.byteOffset = failure.byteOffset;
        return result;
    }
    const json& doc = std::get<json>(parsed);
    Problems p;
    CompareRequest request;
    ObjectReader r(p, doc, "", {"expected", "actual", "metrics", "heatmap", "legend", "threshold", "mask", "objects", "pass", "object_pass"});
    auto isPngUri = [](const json& v) { return v.is_string() && v.get_ref<const std::string&>().rfind("data:image/png;base64,", 0) == 0; };
    auto notPngUri = [&](const std::string& pointer) {
        p.add(pointer, place(pointer) + " must be a data:image/png;base64, URI (no paths or URLs are fetched)");
    };
    auto pngUri = [&](const char* key, std::string& out) {
        if (!r.string(key, out)) return;
        if (!isPngUri(r.get(key))) notPngUri(r.at(key));
    };
    std::vector<Problem> sceneProblems;
    if (r.require("expected")) {
        const json& expected = r.get("expected");
        if (expected.is_object()) {
            // A scene: its problems, in its own document order, under /expected.
            ParseResult scene = parseSceneDocument(expected);
            for (Problem& problem : scene.problems) sceneProblems.push_back({"/expected" + problem.pointer, "expected: " + problem.detail});
            request.expectedScene = std::move(scene.scene);
        } else if (expected.is_string()) {
            pngUri("expected", request.expectedPng);
        } else {
            p.add("/expected", "expected must be a PNG data URI or a scene, not " + std::string(typeName(expected)));
        }
    }
    if (r.require("actual")) {
        // One PNG, or a class of them: [PNG or {"id": "alice", "png": PNG}, ...], ids unique.
        const json& actual = r.get("actual");
        if (actual.is_array()) {
            request.several = true;
            if (actual.empty() || actual.size() > maxSubmissions)
                p.add("/actual", "actual must hold 1.." + std::to_string(maxSubmissions) + " submissions, not " + std::to_string(actual.size()));
            for (size_t i = 0; i < actual.size() && i < maxSubmissions; ++i) {
                std::string at = join("/actual", i);
                Submission s{std::to_string(i), "", at};
                if (actual[i].is_object()) {
                    ObjectReader entry(p, actual[i], at, {"id", "png"});
                    if (entry.string("id", s.id) && (s.id.empty() || s.id.size() > 128))
                        p.add(entry.at("id"), place(entry.at("id")) + " must be 1..128 characters");
                    s.pointer = entry.at("png");
                    if (entry.require("png")) {
                        if (!isPngUri(entry.get("png"))) notPngUri(s.pointer);
                        else s.png = entry.get("png").get<std::string>();
                    }
                } else if (isPngUri(actual[i])) {
                    s.png = actual[i].get<std::string>();
                } else {
                    p.add(at, place(at) + " must be a data:image/png;base64, URI or {\"id\", \"png\"}, not " + std::string(typeName(actual[i])));
                }
                bool duplicate = std::any_of(request.submissions.begin(), request.submissions.end(), [&](const Submission& o) { return o.id == s.id; });
                if (duplicate) p.add(actual[i].is_object() ? join(at, "id") : at, place(at) + ": the id \"" + s.id + "\" is taken by an earlier submission");
                request.submissions.push_back(std::move(s));
            }
        } else if (isPngUri(actual)) {
            request.submissions.push_back({"0", actual.get<std::string>(), "/actual"});
        } else {
            p.add("/actual", "actual must be a data:image/png;base64, URI or an array of submissions, not " +
                                 std::string(actual.is_string() ? "another string (no paths or URLs are fetched)" : typeName(actual)));
        }
    }
    // The metrics by name, and the quantities a pass condition may name: them and pixels_over_fraction.
    static const std::pair<const char*, CompareMetric> names[] = {{"rmse", CompareMetric::Rmse},
                                                                  {"psnr", CompareMetric::Psnr},
                                                                  {"ssim", CompareMetric::Ssim},
                                                                  {"max_abs", CompareMetric::MaxAbs},
                                                                  {"mean_abs", CompareMetric::MeanAbs},
                                                                  {"tolerant_mean_abs", CompareMetric::TolerantMeanAbs},
                                                                  {"pixels_over", CompareMetric::PixelsOver},
                                                                  {"pixels_over_fraction", CompareMetric::PixelsOver}};
    const auto metricNames = std::begin(names), metricNamesEnd = std::end(names) - 1;
    if (r.has("metrics")) {
        const json& metrics = r.get("metrics");
        if (!metrics.is_array() || metrics.empty()) {
            p.add("/metrics", "metrics must be a non-empty array of metric names");
        } else {
            request.metrics.clear();
            for (size_t i = 0; i < metrics.size(); ++i) {
                auto it = std::find_if(metricNames, metricNamesEnd, [&](const auto& n) { return metrics[i].is_string() && metrics[i] == n.first; });
                if (it == metricNamesEnd)
                    p.add(join("/metrics", i),
                          "metrics/" + std::to_string(i) + " must be one of rmse, psnr, ssim, max_abs, mean_abs, tolerant_mean_abs, pixels_over");
                else if (std::find(request.metrics.begin(), request.metrics.end(), it->second) == request.metrics.end())
                    request.metrics.push_back(it->second);
            }
        }
    }
    r.boolean("heatmap", request.heatmap);
    r.boolean("legend", request.legend);
    r.number("threshold", request.threshold, 0, 1);
    const Scene* scene = request.expectedScene ? &*request.expectedScene : nullptr;
    bool expectedPng = r.has("expected") && r.get("expected").is_string();
    if (r.has("mask")) {
        // true (object pixels), a mask PNG, or {"objects": [index or name, ...]}.
        const json& mask = r.get("mask");
        if (mask.is_boolean()) {
            request.mask = mask.get<bool>() ? MaskKind::Coverage : MaskKind::None;
        } else if (isPngUri(mask)) {
            request.mask = MaskKind::Png;
            request.maskPng = mask.get<std::string>();
        } else if (mask.is_object()) {
            ObjectReader objects(p, mask, "/mask", {"objects"});
            if (objects.require("objects")) {
                const json& list = objects.get("objects");
                request.mask = MaskKind::Objects;
                if (expectedPng)
                    p.add("/mask/objects", "mask/objects needs the reference scene as expected (its object pass says which pixels are whose); a PNG cannot");
                else if (!list.is_array() || list.empty())
                    p.add("/mask/objects", "mask/objects must be a non-empty array of object indices or names");
                else if (scene)
                    for (size_t i = 0; i < list.size(); ++i) {
                        std::string at = join("/mask/objects", i);
                        std::optional<uint32_t> found;
                        if (list[i].is_number_unsigned() && list[i].get<uint64_t>() < scene->objects.size()) found = uint32_t(list[i].get<uint64_t>());
                        for (size_t k = 0; list[i].is_string() && k < scene->objects.size() && !found; ++k)
                            if (scene->objects[k].name == list[i].get<std::string>()) found = uint32_t(k);
                        if (!found)
                            p.add(at, place(at) + " must be an index below " + std::to_string(scene->objects.size()) + " or the name of one of expected's objects, not " +
                                          list[i].dump());
                        else request.maskObjects.push_back(*found);
                    }
                std::sort(request.maskObjects.begin(), request.maskObjects.end());
                request.maskObjects.erase(std::unique(request.maskObjects.begin(), request.maskObjects.end()), request.maskObjects.end());
            }
        } else {
            p.add("/mask", "mask must be true or false, a data:image/png;base64, URI (white: compared) or {\"objects\": [...]}, not " +
                               std::string(mask.is_string() ? "another string" : typeName(mask)));
        }
    }
    if (r.boolean("objects", request.perObject) && request.perObject && expectedPng)
        p.add("/objects", "objects: scores per object need the reference scene as expected (its object pass says which pixels are whose); a PNG cannot");
    // {"psnr": {"min": 35}, "pixels_over_fraction": {"max": 0.01}}: every condition must hold, of the
    // scored pixels ("pass") or of each object's ("object_pass").
    auto readPass = [&](const char* key, std::vector<PassCondition>& out) {
        if (!r.has(key)) return;
        const std::string at = join("", key);
        ObjectReader pass(p, r.get(key), at, {"rmse", "psnr", "ssim", "max_abs", "mean_abs", "tolerant_mean_abs", "pixels_over", "pixels_over_fraction"});
        if (pass.ok() && r.get(key).empty()) p.add(at, std::string(key) + " must name at least one condition, e.g. {\"psnr\": {\"min\": 35}}");
        for (const auto& [name, metric] : names) {
            if (!pass.has(name)) continue;
            ObjectReader bounds(p, pass.get(name), pass.at(name), {"min", "max"});
            if (!bounds.ok()) continue;
            PassCondition condition{name, {}, {}};
            double v = 0;
            if (bounds.number("min", v, -1e300, 1e300)) condition.min = v;
            if (bounds.number("max", v, -1e300, 1e300)) condition.max = v;
            if (!condition.min && !condition.max) {
                if (!bounds.has("min") && !bounds.has("max")) p.add(pass.at(name), std::string(key) + "/" + name + " needs a min or a max");
                continue; // else its bad bound is reported already
            }
            if (condition.min && condition.max && *condition.min > *condition.max) {
                p.add(join(pass.at(name), "max"), std::string(key) + "/" + name + "/max is below its min: no value could pass");
                continue;
            }
            if (std::find(request.metrics.begin(), request.metrics.end(), metric) == request.metrics.end()) request.metrics.push_back(metric);
            out.push_back(std::move(condition));
        }
    };
    readPass("pass", request.pass);
    readPass("object_pass", request.objectPass);
    if (!request.objectPass.empty()) {
        if (expectedPng)
            p.add("/object_pass", "object_pass: conditions per object need the reference scene as expected (its object pass says which pixels are whose); a PNG cannot");
        request.perObject = true; // the scores they are checked on
    }
    std::vector<Problem> all = std::move(p.list());
    all.insert(all.end(), sceneProblems.begin(), sceneProblems.end());
    if (!all.empty()) {
        result.status = 422;
        result.problems = inDocumentOrder(doc, std::move(all));
        return result;
    }
    result.request = std::move(request);
    return result;
}

} // namespace trompe
