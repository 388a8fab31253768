#include "Differential.h"

#include "assets/PngCodec.h"
#include "protocol/SceneParser.h"

#include <boost/beast/core/detail/base64.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

namespace trompe::reference {

using nlohmann::json;

std::function<bool(int, int)> interiorOf(const Result& ref, bool oneTriangle) {
    return [&ref, oneTriangle](int x, int y) {
        const int W = ref.image.width, H = ref.image.height;
        const size_t p = size_t(y) * W + x;
        int64_t id = ref.triangle[p];
        // Format 1.2: blend layers over the background cover a pixel too.
        uint64_t layers = ref.layers.empty() ? 0 : ref.layers[p];
        // Format 1.2's instances share their object's triangle ids: the instance tells them apart
        // (two instances of one object meet at an edge, as two objects do).
        int instance = ref.instance.empty() ? 0 : ref.instance[p];
        if (id < 0 && layers == 0) return false;
        for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
                int qx = x + dx, qy = y + dy;
                if (qx < 0 || qy < 0 || qx >= W || qy >= H) return false;
                const size_t q = size_t(qy) * W + qx;
                int64_t t = ref.triangle[q];
                if (oneTriangle ? t != id : (t >> 32) != (id >> 32)) return false;
                if (!ref.instance.empty() && ref.instance[q] != instance) return false;
                // Conformance, version 1.2: a neighbourhood that does not share one shadow
                // decision per light, or one sequence of surfaces (the opaque one, then the
                // blend layers), is an edge.
                if (!ref.shadowed.empty() && ref.shadowed[q] != ref.shadowed[p]) return false;
                if (!ref.layers.empty() && ref.layers[q] != layers) return false;
            }
        return true;
    };
}

namespace {

// Why `actual` cannot be compared with an image of this shape, or "".
std::string mismatch(const Image& actual, int width, int height, int channels, int bitDepth) {
    if (actual.width == width && actual.height == height && actual.channels == channels && actual.bitDepth == bitDepth) return "";
    auto shape = [](int w, int h, int c, int d) {
        return std::to_string(w) + "x" + std::to_string(h) + ", " + std::to_string(c) + " channels of " + std::to_string(d) + " bits";
    };
    return "the image is " + shape(actual.width, actual.height, actual.channels, actual.bitDepth) + ", the reference's " +
           shape(width, height, channels, bitDepth);
}

// A channel's level, 8- or 16-bit.
int levelAt(const Image& image, int x, int y, int k) {
    return image.bitDepth == 16 ? image.sample16(x, y, k) : image.at(x, y)[k];
}

// Counts one compared pixel `beyond` levels off the accepted range.
void count(Conformance& c, int x, int y, int beyond, int levels) {
    ++c.pixels;
    c.worst = std::max(c.worst, beyond);
    if (beyond > levels && !c.over++) c.firstX = x, c.firstY = y;
}

} // namespace

Conformance conformance(const Image& actual, const Result& ref, bool oneTriangle, int levels, const std::function<bool(int, int)>& include) {
    Conformance c;
    const int W = ref.image.width, H = ref.image.height, n = ref.image.channels;
    c.error = mismatch(actual, W, H, n, ref.image.bitDepth);
    if (!c.error.empty()) return c.over = 1, c;
    auto interior = interiorOf(ref, oneTriangle);
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            if (!interior(x, y) || (include && !include(x, y))) continue;
            size_t p = size_t(y) * W + x;
            if (ref.tie[p]) {
                ++c.ties;
                continue;
            }
            int beyond = 0;
            for (int k = 0; k < n; ++k) {
                int v = levelAt(actual, x, y, k), lo = ref.low[p * n + k], hi = ref.high[p * n + k];
                beyond = std::max({beyond, lo - v, v - hi});
            }
            count(c, x, y, beyond, levels);
        }
    return c;
}

namespace {

// Whether coordinate `axis` (0: u′, 1: v′) crosses an integer over the 3×3 neighbourhood of an
// interior pixel: its range over the nine centres, widened by the tolerance, holds one (a fract
// that wraps, or that may wrap within the tolerance), or spans more than ½ (the mapping's own jump
// by 1 at a cylindrical or spherical seam, an integer crossed once unwrapped; or a pole).
bool crossesInteger(const Result& ref, int x, int y, int axis, double tolerance) {
    const int W = ref.image.width;
    double lo = HUGE_VAL, hi = -HUGE_VAL;
    for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
            double w = ref.uv[2 * (size_t(y + dy) * W + size_t(x + dx)) + size_t(axis)];
            lo = std::min(lo, w), hi = std::max(hi, w);
        }
    return std::floor(lo - tolerance) != std::floor(hi + tolerance) || hi - lo > 0.5;
}

} // namespace

Conformance uvConformance(const Image& actual, const Result& ref, int levels) {
    Conformance c;
    c.image = "uv";
    const int W = ref.image.width, H = ref.image.height;
    c.error = mismatch(actual, W, H, 3, 16);
    if (!c.error.empty()) return c.over = 1, c;
    const Image expected = bufferImage(ref, Buffer::Uv, W, H);
    const double tolerance = levels / 65535.0;
    auto interior = interiorOf(ref, true);
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            if (!interior(x, y) || crossesInteger(ref, x, y, 0, tolerance) || crossesInteger(ref, x, y, 1, tolerance)) continue;
            // A box face or cylinder cap within 10⁻⁵ of its tie, or a coplanar overlap, may go
            // either way. (Result keeps one tie per pixel: the colour's own ties skip it too.)
            if (ref.tie[size_t(y) * W + x]) {
                ++c.ties;
                continue;
            }
            int beyond = 0;
            for (int k = 0; k < 3; ++k) beyond = std::max(beyond, std::abs(levelAt(actual, x, y, k) - levelAt(expected, x, y, k)));
            count(c, x, y, beyond, levels);
        }
    return c;
}

Conformance idConformance(const Image& actual, const Result& ref) {
    Conformance c;
    c.image = "object_id";
    const int W = ref.image.width, H = ref.image.height;
    c.error = mismatch(actual, W, H, 1, 16);
    if (!c.error.empty()) return c.over = 1, c;
    const Image expected = bufferImage(ref, Buffer::ObjectId, W, H);
    auto interior = interiorOf(ref, true);
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            if (!interior(x, y)) continue;
            if (ref.tie[size_t(y) * W + x]) {
                ++c.ties;
                continue;
            }
            count(c, x, y, std::abs(levelAt(actual, x, y, 0) - levelAt(expected, x, y, 0)), 0);
        }
    return c;
}

namespace {

// splitmix64: the same numbers on every platform (std's distributions are not specified exactly).
class Random {
public:
    // The seed is mixed first: seeds s and s + 1 must not give shifted copies of one sequence.
    explicit Random(uint64_t seed) : state_(mix(seed ^ 0x632BE59BD9B4E019ull)) {}
    uint64_t next() { return mix(state_ += 0x9E3779B97F4A7C15ull); }
    double uniform(double lo = 0, double hi = 1) { return lo + (hi - lo) * double(next() >> 11) * 0x1.0p-53; }
    int integer(int lo, int hi) { return lo + int(next() % uint64_t(hi - lo + 1)); } // inclusive
    bool chance(double p) { return uniform() < p; }
    template <class T> const T& pick(const std::vector<T>& v) { return v[next() % v.size()]; }
    // A value rounded to 3 decimals: scenes stay readable, saved failures stay short.
    double round3(double lo, double hi) { return std::round(uniform(lo, hi) * 1000) / 1000; }
    json colour(double lo = 0, double hi = 1) { return {round3(lo, hi), round3(lo, hi), round3(lo, hi)}; }
    json direction() {
        for (;;) {
            double x = uniform(-1, 1), y = uniform(-1, 1), z = uniform(-1, 1);
            if (x * x + y * y + z * z > 0.05) return {std::round(x * 1000) / 1000, std::round(y * 1000) / 1000, std::round(z * 1000) / 1000};
        }
    }

private:
    static uint64_t mix(uint64_t z) {
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        return z ^ (z >> 31);
    }
    uint64_t state_;
};

json primitive(Random& r, std::set<std::string>& f) {
    std::string kind = r.pick<std::string>({"sphere", "cylinder", "cone", "cube", "plane", "torus", "house"});
    f.insert("primitive:" + kind);
    json m = {{"primitive", kind}};
    if (kind == "sphere") m.update({{"radius", r.round3(0.6, 1.2)}, {"slices", r.integer(6, 24)}, {"stacks", r.integer(3, 12)}});
    if (kind == "cylinder" || kind == "cone") {
        m.update({{"radius", r.round3(0.5, 1.1)}, {"height", r.round3(0.8, 2)}, {"slices", r.integer(5, 24)}});
        if (r.chance(0.3)) m["caps"] = false, f.insert("caps:false");
    }
    if (kind == "cube") m["size"] = r.round3(0.8, 1.8);
    if (kind == "plane") m.update({{"size", r.round3(1, 2.5)}, {"subdivisions", r.integer(1, 3)}});
    if (kind == "torus") m.update({{"radius", r.round3(0.6, 1)}, {"tube", r.round3(0.15, 0.45)}, {"slices", r.integer(8, 24)}, {"stacks", r.integer(4, 12)}});
    return m;
}

// A small height field as an inline mesh: 3×3 quads, optional normals, uvs, colours.
json inlineMesh(Random& r, std::set<std::string>& f) {
    f.insert("mesh:inline");
    const int n = 3;
    json positions = json::array(), uvs = json::array(), colours = json::array(), indices = json::array();
    for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) {
            double x = -1 + 2.0 * i / n, z = -1 + 2.0 * j / n;
            positions.insert(positions.end(), {x, r.round3(-0.4, 0.4), z});
            uvs.insert(uvs.end(), {double(i) / n, double(j) / n});
            colours.insert(colours.end(), {r.round3(0.2, 1), r.round3(0.2, 1), r.round3(0.2, 1)});
        }
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            int a = j * (n + 1) + i, b = a + 1, c = a + n + 1, d = c + 1; // counter-clockwise seen from +y
            indices.insert(indices.end(), {a, c, b, b, c, d});
        }
    json m = {{"positions", positions}, {"indices", indices}};
    if (r.chance(0.6)) m["uvs"] = uvs, f.insert("mesh:uvs");
    if (r.chance(0.6)) m["colors"] = colours, f.insert("vertex_colors");
    std::string weighting = r.pick<std::string>({"uniform", "area", "angle"});
    m["normal_weighting"] = weighting, f.insert("normal_weighting:" + weighting);
    if (r.chance(0.3)) m["crease_angle"] = r.integer(10, 60), f.insert("crease_angle");
    return m;
}

json texture(Random& r, std::set<std::string>& f) {
    json t;
    int kind = r.integer(0, 3);
    if (kind <= 1) {
        int w = r.integer(1, 6), h = r.integer(1, 6);
        std::vector<uint8_t> rgba(size_t(4 * w * h));
        for (auto& v : rgba) v = uint8_t(r.integer(0, 255));
        if (kind == 0) {
            t["source"] = {{"texels", {{"width", w}, {"height", h}, {"rgba8", rgba}}}};
            f.insert("texture:texels");
        } else {
            Image img{w, h, 4, std::vector<uint8_t>(rgba.size())};
            for (size_t y = 0, row = 4 * size_t(w); y < size_t(h); ++y)
                std::copy_n(rgba.begin() + row * y, row, img.pixels.begin() + row * (h - 1 - y)); // bottom row is t = 0
            std::string bytes = encodePng(img, PngCompression::Fast), b64(boost::beast::detail::base64::encoded_size(bytes.size()), '\0');
            b64.resize(boost::beast::detail::base64::encode(b64.data(), bytes.data(), bytes.size()));
            t["source"] = {{"image", "data:image/png;base64," + b64}};
            f.insert("texture:image");
        }
    } else if (kind == 2) {
        int w = r.pick<int>({8, 16, 30, 64}), h = r.pick<int>({8, 16, 30, 64});
        t["source"] = {{"checker", {{"size", {w, h}}, {"cells", {r.integer(1, 6), r.integer(1, 6)}}, {"colors", {r.colour(), r.colour()}}}}};
        f.insert("texture:checker");
    } else {
        t["source"] = {{"uv_grid", {{"size", {r.pick<int>({16, 32, 64}), r.pick<int>({16, 32, 64})}}}}};
        f.insert("texture:uv_grid");
    }
    const std::vector<std::string> wraps = {"repeat", "mirrored_repeat", "clamp", "clamp_to_border"};
    if (r.chance(0.3)) {
        std::string s = r.pick(wraps), u = r.pick(wraps);
        t["wrap"] = {{"s", s}, {"t", u}};
        f.insert("wrap:" + s), f.insert("wrap:" + u), f.insert("wrap:per_axis");
    } else {
        std::string w = r.pick(wraps);
        t["wrap"] = w, f.insert("wrap:" + w);
    }
    if (r.chance(0.5)) t["border_color"] = {r.round3(0, 1), r.round3(0, 1), r.round3(0, 1), r.round3(0, 1)};
    std::string filter = r.pick<std::string>({"nearest", "linear"});
    t["filter"] = filter, f.insert("filter:" + filter);
    return t;
}

json material(Random& r, std::set<std::string>& f, const json& textures) {
    json m;
    if (r.chance(0.8)) m["diffuse"] = r.colour();
    if (r.chance(0.3)) m["ambient"] = r.colour(), f.insert("material:ambient");
    if (r.chance(0.6)) m["specular"] = r.colour(), f.insert("material:specular");
    if (r.chance(0.6)) m["shininess"] = r.pick<double>({0, 1, 5, 16, 32, 90, 400});
    if (r.chance(0.2)) m["emission"] = r.colour(0, 0.3), f.insert("material:emission");
    if (!textures.empty() && r.chance(0.6)) {
        auto it = textures.begin();
        std::advance(it, r.integer(0, int(textures.size()) - 1));
        m["texture"] = it.key();
        std::string combine = r.pick<std::string>({"modulate", "replace", "blend", "decal"});
        m["combine"] = combine, f.insert("combine:" + combine);
        if (combine == "blend") m["blend_color"] = r.colour();
    }
    if (r.chance(0.3)) m["vertex_colors"] = "ignore", f.insert("vertex_colors:ignore");
    json toon;
    if (r.chance(0.4)) toon["shadow"] = r.colour();
    if (r.chance(0.5)) toon["threshold"] = r.round3(0.1, 0.8);
    if (r.chance(0.3)) toon["highlight"] = r.colour();
    if (r.chance(0.5)) toon["highlight_threshold"] = r.round3(0.5, 0.98);
    if (r.chance(0.3)) toon["outline"] = r.colour();
    toon["outline_width"] = r.integer(0, 3);
    if (toon["outline_width"] != 0) f.insert("toon:outline");
    m["toon"] = toon;
    return m;
}

json light(Random& r, std::set<std::string>& f) {
    std::string type = r.pick<std::string>({"ambient", "directional", "point", "spot"});
    f.insert("light:" + type);
    json l = {{"type", type}};
    if (r.chance(0.7)) {
        // Bright lights (up to 3.5) multiply every error of a texture or a material below them.
        bool bright = type != "ambient" && r.chance(0.3);
        l["color"] = r.colour(bright ? 1.5 : 0, type == "ambient" ? 0.4 : bright ? 3.5 : 1.6);
        if (bright) f.insert("light:bright");
    } else {
        f.insert("light:default_color");
    }
    if (type == "ambient") {
        if (!l.contains("color")) l["color"] = r.colour(0, 0.3); // a default white ambient washes everything out
        return l;
    }
    bool view = r.chance(0.25);
    if (view) l["space"] = "view", f.insert("light:view");
    if (type == "directional") l["direction"] = r.direction();
    if (type == "point" || type == "spot") {
        l["position"] = view ? json{r.round3(-2, 2), r.round3(-2, 2), r.round3(-1, 2)} : json{r.round3(-4, 4), r.round3(-1, 5), r.round3(-4, 4)};
        if (r.chance(0.4)) l["attenuation"] = {r.round3(0.3, 1), r.round3(0, 0.3), r.round3(0, 0.1)}, f.insert("light:attenuation");
    }
    if (type == "spot") {
        // Aimed near the origin (view space: down −z), so the cone shows.
        l["direction"] = view ? json{r.round3(-0.3, 0.3), r.round3(-0.3, 0.3), -1}
                              : json{-l["position"][0].get<double>(), -l["position"][1].get<double>(), -l["position"][2].get<double>()};
        if (!view && l["direction"] == json{0, 0, 0}) l["direction"] = {0, -1, 0};
        l["cutoff"] = r.integer(10, 60);
        if (r.chance(0.5)) l["exponent"] = r.integer(0, 16);
    }
    if (r.chance(0.2)) l["ambient"] = r.colour(0, 0.2), f.insert("light:ambient_term");
    if (r.chance(0.1)) l["enabled"] = false, f.insert("light:disabled");
    return l;
}

json transform(Random& r, std::set<std::string>& f) {
    json t;
    if (r.chance(0.15)) {
        // A general affine matrix: a rotation about z, a shear and a translation (column-major).
        double a = r.uniform(0, 2 * M_PI), s = r.round3(-0.4, 0.4), k = r.round3(0.6, 1.1);
        t["matrix"] = {k * std::cos(a), k * std::sin(a), 0, 0, -std::sin(a) + s, std::cos(a), 0, 0, 0, 0, k, 0, r.round3(-1, 1),
                       r.round3(-1, 1), r.round3(-1, 1), 1};
        f.insert("transform:matrix");
        return t;
    }
    if (r.chance(0.7)) t["translate"] = {r.round3(-1.2, 1.2), r.round3(-1, 1), r.round3(-1.2, 1.2)};
    if (r.chance(0.6)) {
        if (r.chance(0.5)) {
            t["rotate"] = {{"axis", r.direction()}, {"angle", r.round3(-180, 180)}};
        } else {
            t["rotate"] = {{"quaternion", {r.round3(-1, 1), r.round3(-1, 1), r.round3(-1, 1), r.round3(0.1, 1)}}};
            f.insert("transform:quaternion");
        }
    }
    if (r.chance(0.4)) {
        if (r.chance(0.5)) {
            t["scale"] = r.round3(0.5, 1.1);
        } else {
            json s = {r.round3(0.5, 1.2), r.round3(0.5, 1.2), r.round3(0.5, 1.2)};
            if (r.chance(0.3)) s[r.integer(0, 2)] = -s[0].get<double>(), f.insert("transform:mirrored");
            t["scale"] = s;
        }
    }
    return t;
}

json uvMapping(Random& r, std::set<std::string>& f, bool meshHasUvs) {
    json m;
    std::string type = r.pick<std::string>({"given", "planar", "cylindrical", "spherical", "box"});
    if (type == "given" && !meshHasUvs) type = "planar"; // "given" without uvs is a 422
    m["type"] = type, f.insert("mapping:" + type);
    if (r.chance(0.5)) m["axis"] = r.pick<std::string>({"x", "y", "z"});
    if (r.chance(0.3)) m["center"] = r.chance(0.5) ? json("centroid") : json{r.round3(-0.3, 0.3), r.round3(-0.3, 0.3), r.round3(-0.3, 0.3)};
    if (r.chance(0.3)) m["evaluate"] = "vertex", f.insert("evaluate:vertex");
    if (r.chance(0.4)) m["scale"] = {r.round3(0.5, 3), r.round3(0.5, 3)};
    if (r.chance(0.4)) m["offset"] = {r.round3(-0.5, 0.5), r.round3(-0.5, 0.5)};
    return m;
}

const std::vector<std::string> modes = {"flat", "gouraud", "phong", "toon", "unlit", "normals"};

// A light that casts shadows, from above the scene so that a ground plane shows them.
json shadowLight(Random& r, std::set<std::string>& f) {
    std::string type = r.pick<std::string>({"directional", "point", "spot"});
    json l = {{"type", type}, {"shadows", true}};
    if (type == "directional") l["direction"] = {r.round3(-0.8, 0.8), r.round3(-1, -0.4), r.round3(-0.8, 0.8)};
    if (type != "directional") l["position"] = {r.round3(-3, 3), r.round3(2.5, 5), r.round3(-3, 3)};
    if (type == "spot") {
        l["direction"] = {-l["position"][0].get<double>(), -l["position"][1].get<double>(), -l["position"][2].get<double>()};
        l["cutoff"] = r.integer(20, 60);
    }
    if (r.chance(0.5)) l["color"] = r.colour(0.4, 1.2);
    f.insert("shadows:" + type);
    return l;
}

// Format 1.2's shadows on about two scenes in five, drawn from a generator of their own (the seed
// mixed apart from the scene's): every draw of randomScene before this is unchanged, so a seed
// whose scene gets no shadows makes exactly the scene it made before shadows existed. Shadowing
// lights of every type, a ground plane to receive, self-shadowing shapes, and objects that do not
// cast or do not receive.
void addShadows(json& s, uint64_t seed, std::set<std::string>& f) {
    Random r(seed ^ 0x5AD0C0FFEE5AD0C0ull);
    if (!r.chance(0.4)) return;
    s["version"] = 1.2;
    f.insert("shadows");
    if (!s.contains("lights")) s["lights"] = json::array({{{"type", "ambient"}, {"color", {0.1, 0.1, 0.1}}}, {{"type", "point"}, {"position", {3, 3, 5}}}});
    bool any = false;
    for (json& l : s["lights"])
        if (l["type"] != "ambient" && r.chance(0.6)) l["shadows"] = true, any = true, f.insert("shadows:" + l["type"].get<std::string>());
    if (!any || r.chance(0.3)) s["lights"].push_back(shadowLight(r, f));
    json& objects = s["objects"];
    if (r.chance(0.6)) {
        s["meshes"]["ground"] = {{"primitive", "plane"}, {"size", r.round3(5, 8)}, {"subdivisions", r.integer(1, 4)}};
        objects.push_back({{"mesh", "ground"}, {"transform", {{"translate", {0, r.round3(-1.6, -1.1), 0}}}}});
        f.insert("shadows:ground");
    }
    if (r.chance(0.5)) {
        std::string kind = r.pick<std::string>({"torus", "house", "cube"});
        s["meshes"]["caster"] = {{"primitive", kind}};
        if (kind == "torus")
            s["meshes"]["caster"].update({{"radius", 0.8}, {"tube", r.round3(0.2, 0.4)}, {"slices", r.integer(12, 24)}, {"stacks", r.integer(6, 12)}});
        json o = {{"mesh", "caster"},
                  {"material", "m1"},
                  {"transform", {{"rotate", {{"axis", r.direction()}, {"angle", r.round3(-90, 90)}}}, {"scale", r.round3(0.5, 0.9)}}}};
        objects.push_back(o);
        f.insert("shadows:self_" + kind);
    }
    for (json& o : objects) {
        if (r.chance(0.15)) o["cast_shadows"] = false, f.insert("shadows:no_cast");
        if (r.chance(0.15)) o["receive_shadows"] = false, f.insert("shadows:no_receive");
        f.insert("shadows:" + o.value("shading", s["shading"].get<std::string>()));
    }
}

// Format 1.2's 16-bit colour and uv buffer, each on about one scene in eight, drawn from a
// generator of their own (as addShadows): a scene that gets neither is unchanged.
void addOutputFormat(json& s, uint64_t seed, std::set<std::string>& f) {
    Random r(seed ^ 0x16B17DE9700C0DE5ull);
    bool deep = r.chance(0.125), uv = r.chance(0.125);
    if (!deep && !uv) return;
    s["version"] = 1.2;
    if (deep) s["output"]["bit_depth"] = 16, f.insert("bit_depth:16");
    if (uv) s["output"]["buffers"] = json::array({"color", "uv"}), f.insert("buffer:uv");
}

// A texels texture whose alpha varies (0, 255 and between), for the mask and blend materials.
json alphaTexture(Random& r) {
    int w = r.integer(1, 4), h = r.integer(1, 4);
    std::vector<int> rgba;
    for (int k = 0; k < w * h; ++k) {
        rgba.insert(rgba.end(), {r.integer(0, 255), r.integer(0, 255), r.integer(0, 255)});
        rgba.push_back(r.chance(0.25) ? 0 : r.chance(0.3) ? 255 : r.integer(1, 254));
    }
    return {{"source", {{"texels", {{"width", w}, {"height", h}, {"rgba8", rgba}}}}},
            {"wrap", r.pick<std::string>({"repeat", "clamp"})},
            {"filter", r.pick<std::string>({"nearest", "linear"})}};
}

// A pane of 3×3 quads in z = 0 (facing +z), with uvs and RGBA vertex colours of varying alpha.
json rgbaPane(Random& r) {
    const int n = 3;
    json positions = json::array(), uvs = json::array(), colours = json::array(), indices = json::array();
    for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) {
            positions.insert(positions.end(), {-1.2 + 2.4 * i / n, -1.2 + 2.4 * j / n, r.round3(-0.2, 0.2)});
            uvs.insert(uvs.end(), {double(i) / n, double(j) / n});
            colours.insert(colours.end(), {r.round3(0.2, 1), r.round3(0.2, 1), r.round3(0.2, 1), r.chance(0.2) ? 0.0 : r.chance(0.2) ? 1.0 : r.round3(0, 1)});
        }
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            int a = j * (n + 1) + i, b = a + 1, c = a + n + 1, d = c + 1; // counter-clockwise seen from +z
            indices.insert(indices.end(), {a, b, c, b, d, c});
        }
    return {{"positions", positions}, {"uvs", uvs}, {"colors", colours}, {"indices", indices}};
}

// A value of [0, 1] with its ends (0 and 1) each drawn about one time in six.
double withEnds(Random& r) {
    return r.chance(1.0 / 6) ? 0.0 : r.chance(0.2) ? 1.0 : r.round3(0.05, 0.95);
}

// Format 1.2's alpha_mode mask or blend on a material, with an opacity and (mask) a cutoff.
void makeTransparent(Random& r, json& m, std::set<std::string>& f) {
    std::string mode = r.pick<std::string>({"mask", "blend"});
    m["alpha_mode"] = mode, f.insert("alpha:" + mode);
    if (r.chance(0.8)) m["opacity"] = withEnds(r);
    if (mode == "mask" && r.chance(0.8)) m["alpha_cutoff"] = withEnds(r);
    bool textured = m.contains("texture") && m.value("combine", "modulate") != "blend" && m.value("combine", "modulate") != "decal";
    if (textured) f.insert("alpha:texture");
}

// Format 1.2's transparency on about one scene in four, drawn from a generator of its own (as
// addShadows): some materials mask or blend, a transparent material "glass" with a texture whose
// alpha varies or a pane of RGBA vertex colours, one or two objects of it, and backgrounds opaque
// and transparent.
void addTransparency(json& s, uint64_t seed, std::set<std::string>& f) {
    Random r(seed ^ 0xA1FAB1E4DC0FFEEDull);
    if (!r.chance(0.25)) return;
    s["version"] = 1.2;
    f.insert("alpha");
    for (auto& [name, m] : s["materials"].items())
        if (r.chance(0.5)) makeTransparent(r, m, f);
    json glass = {{"diffuse", r.colour(0.2, 1)}};
    if (r.chance(0.6)) {
        s["textures"]["alpha_texture"] = alphaTexture(r);
        glass["texture"] = "alpha_texture", glass["combine"] = r.pick<std::string>({"modulate", "replace"});
    }
    makeTransparent(r, glass, f);
    s["materials"]["glass"] = glass;
    bool pane = r.chance(0.5);
    s["meshes"]["glass"] = pane ? rgbaPane(r) : json{{"primitive", r.pick<std::string>({"sphere", "cube", "plane", "torus"})}};
    if (pane) f.insert("alpha:vertex");
    for (int k = r.integer(1, 2); k > 0; --k) {
        json o = {{"mesh", "glass"}, {"material", "glass"}};
        json t = transform(r, f);
        if (!t.empty()) o["transform"] = t;
        s["objects"].push_back(o);
    }
    if (r.chance(0.6)) {
        bool transparent = r.chance(0.5);
        s["output"]["background"] = {r.round3(0, 1), r.round3(0, 1), r.round3(0, 1), transparent ? 0.0 : 1.0};
        s["output"]["channels"] = 4;
        f.erase("channels:3");
        f.insert(transparent ? "alpha:background_transparent" : "alpha:background_opaque");
    }
}

// A rotation matrix (column-major 3×3) about the unit axis (x, y, z) by `angle` radians, counter-
// clockwise seen from the axis's tip (Rodrigues).
std::array<double, 9> rotation(double x, double y, double z, double angle) {
    double c = std::cos(angle), s = std::sin(angle), t = 1 - c;
    return {t * x * x + c,     t * x * y + s * z, t * x * z - s * y, t * x * y - s * z, t * y * y + c,
            t * y * z + s * x, t * x * z + s * y, t * y * z - s * x, t * z * z + c};
}

// One of format 1.2's instance transforms, of every form the format gives a transform (never empty):
// a general affine matrix (a rotation about a random axis, a shear, a scale and a translation), or
// translate, rotate (axis-angle or quaternion) and scale; about one in five mirrored (a negative
// determinant: the matrix's first column negated, or one scale component). Smaller than the objects'
// own transforms and spread about the origin, so that up to eight of them overlap in the view.
json instanceTransform(Random& r, std::set<std::string>& f) {
    json t;
    bool mirrored = r.chance(0.2);
    if (mirrored) f.insert("instances:mirrored");
    if (r.chance(0.25)) {
        json axis = r.direction();
        double ax = axis[0].get<double>(), ay = axis[1].get<double>(), az = axis[2].get<double>(), n = std::sqrt(ax * ax + ay * ay + az * az);
        std::array<double, 9> R = rotation(ax / n, ay / n, az / n, r.uniform(-M_PI, M_PI));
        double shear = r.round3(-0.3, 0.3), k = r.round3(0.45, 0.85), flip = mirrored ? -1 : 1;
        // M = R · Shear(x += shear·y) · k: column 0 = k·R₀, column 1 = k·(shear·R₀ + R₁), column 2 = k·R₂.
        std::array<double, 9> M{};
        for (int row = 0; row < 3; ++row) {
            M[size_t(row)] = flip * k * R[size_t(row)];
            M[size_t(3 + row)] = k * (shear * R[size_t(row)] + R[size_t(3 + row)]);
            M[size_t(6 + row)] = k * R[size_t(6 + row)];
        }
        auto rounded = [](double v) { return std::round(v * 10000) / 10000; };
        t["matrix"] = {rounded(M[0]), rounded(M[1]), rounded(M[2]), 0, rounded(M[3]),       rounded(M[4]),   rounded(M[5]),       0,
                       rounded(M[6]), rounded(M[7]), rounded(M[8]), 0, r.round3(-1.5, 1.5), r.round3(-1, 1), r.round3(-1.5, 1.5), 1};
        f.insert("instances:matrix");
        return t;
    }
    if (r.chance(0.85)) t["translate"] = {r.round3(-1.5, 1.5), r.round3(-1, 1), r.round3(-1.5, 1.5)}, f.insert("instances:translate");
    if (r.chance(0.7)) {
        if (r.chance(0.5)) {
            t["rotate"] = {{"axis", r.direction()}, {"angle", r.round3(-180, 180)}};
            f.insert("instances:axis_angle");
        } else {
            t["rotate"] = {{"quaternion", {r.round3(-1, 1), r.round3(-1, 1), r.round3(-1, 1), r.round3(0.1, 1)}}};
            f.insert("instances:quaternion");
        }
    }
    if (mirrored || r.chance(0.6)) {
        if (!mirrored && r.chance(0.4)) {
            t["scale"] = r.round3(0.4, 0.9);
        } else {
            json s = {r.round3(0.4, 0.9), r.round3(0.4, 0.9), r.round3(0.4, 0.9)};
            if (mirrored) s[r.integer(0, 2)] = -s[0].get<double>();
            t["scale"] = s;
        }
        f.insert("instances:scale");
    }
    if (t.empty()) t["translate"] = {r.round3(-1.5, 1.5), r.round3(-1, 1), r.round3(-1.5, 1.5)}, f.insert("instances:translate");
    return t;
}

// Format 1.2's instances on about one scene in four, drawn from a generator of their own (as
// addShadows; after the other additions, so that their objects get instances too: blend and mask
// glass, shadow casters, toon objects): about half the objects (at least one; never the shadows'
// ground plane) are drawn once per transform of 1..8 random instances in place of their transform,
// and some of these scenes ask for the object_id (and the uv) buffer. A scene that gets none is
// unchanged.
void addInstances(json& s, uint64_t seed, std::set<std::string>& f) {
    Random r(seed ^ 0x1457A11CE5EEDBEDull);
    if (!r.chance(0.25)) return;
    s["version"] = 1.2;
    f.insert("instances");
    json& objects = s["objects"];
    std::vector<size_t> candidates;
    for (size_t k = 0; k < objects.size(); ++k)
        if (objects[k]["mesh"] != "ground") candidates.push_back(k);
    std::vector<bool> chosen(objects.size(), false);
    bool any = false;
    for (size_t k : candidates) chosen[k] = r.chance(0.5), any = any || chosen[k];
    if (!any) chosen[r.pick(candidates)] = true;
    bool shadows = false;
    if (s.contains("lights"))
        for (const json& l : s["lights"]) shadows = shadows || l.value("shadows", false);
    for (size_t k : candidates) {
        if (!chosen[k]) continue;
        json& o = objects[k];
        o.erase("transform"); // with instances a transform is a 422
        int count = r.chance(0.15) ? 1 : r.integer(2, 8);
        f.insert(count == 1 ? "instances:one" : "instances:many");
        json instances = json::array();
        for (int i = 0; i < count; ++i) instances.push_back(instanceTransform(r, f));
        o["instances"] = instances;
        const std::string mode = o.value("shading", s["shading"].get<std::string>());
        f.insert("instances:" + mode);
        if (o.contains("material") && s["materials"].contains(o["material"].get<std::string>())) {
            const std::string alpha = s["materials"][o["material"].get<std::string>()].value("alpha_mode", "opaque");
            if (alpha != "opaque") f.insert("instances:" + alpha);
        }
        if (o.contains("cull")) f.insert("instances:cull");
        if (!o.value("visible", true)) f.insert("instances:invisible");
        if (shadows) f.insert("instances:shadows");
    }
    // The buffers asked, in one order: color, then object_id, then uv.
    json& output = s["output"];
    bool ids = r.chance(0.4), uv = r.chance(0.15) || f.count("buffer:uv");
    if (ids) f.insert("buffer:object_id"), f.insert("instances:buffer:object_id");
    if (uv) f.insert("buffer:uv"), f.insert("instances:buffer:uv");
    if (!ids && !uv) return;
    output["buffers"] = json::array({"color"});
    if (ids) output["buffers"].push_back("object_id");
    if (uv) output["buffers"].push_back("uv");
}

} // namespace

RandomScene randomScene(uint64_t seed, int size) {
    Random r(seed);
    RandomScene out;
    auto& f = out.features;
    json s = {{"version", 1}};
    json output = {{"width", size}, {"height", r.chance(0.3) ? size * 3 / 4 : size}};
    if (r.chance(0.5)) {
        bool transparent = r.chance(0.3);
        output["background"] = {r.round3(0, 1), r.round3(0, 1), r.round3(0, 1), transparent ? 0.0 : 1.0};
        f.insert(transparent ? "background:transparent" : "background:colour");
    }
    if (r.chance(0.2)) output["channels"] = 3, f.insert("channels:3");
    if (r.chance(0.3)) output["color_space"] = "srgb", f.insert("color_space:srgb");
    s["output"] = output;

    json camera;
    double yaw = r.uniform(-M_PI, M_PI), pitch = r.uniform(-1.0, 1.0), dist = r.uniform(3.5, 6);
    camera["eye"] = {std::round(dist * std::cos(pitch) * std::sin(yaw) * 1000) / 1000, std::round(dist * std::sin(pitch) * 1000) / 1000,
                     std::round(dist * std::cos(pitch) * std::cos(yaw) * 1000) / 1000};
    if (r.chance(0.5)) camera["target"] = {r.round3(-0.3, 0.3), r.round3(-0.3, 0.3), r.round3(-0.3, 0.3)};
    if (r.chance(0.3)) {
        camera["type"] = "orthographic", camera["height"] = r.round3(2.5, 5), f.insert("camera:orthographic");
    } else {
        camera["fov_y"] = r.integer(30, 70);
    }
    if (r.chance(0.15)) {
        camera["near"] = std::round((dist - r.uniform(0.4, 1.2)) * 1000) / 1000; // cuts into the scene
        f.insert("camera:near_given");
    }
    if (r.chance(0.1)) camera["far"] = std::round((dist + r.uniform(0.2, 1.5)) * 1000) / 1000, f.insert("camera:far_given");
    s["camera"] = camera;

    std::string shading = r.pick(modes);
    s["shading"] = shading;
    if (r.chance(0.4)) s["specular_model"] = "blinn", f.insert("specular:blinn");
    if (r.chance(0.3)) s["separate_specular"] = false, f.insert("separate_specular:false");
    if (r.chance(0.85)) {
        json lights = json::array();
        for (int i = r.integer(0, 3); i > 0; --i) lights.push_back(light(r, f));
        s["lights"] = lights;
        if (lights.empty()) f.insert("lights:none");
    } else {
        f.insert("lights:default");
    }
    json textures = json::object();
    for (int i = r.integer(0, 2); i > 0; --i) textures["t" + std::to_string(i)] = texture(r, f);
    s["textures"] = textures;
    json materials = json::object();
    for (int i = r.integer(1, 3); i > 0; --i) materials["m" + std::to_string(i)] = material(r, f, textures);
    s["materials"] = materials;
    json meshes = json::object();
    int meshCount = r.integer(1, 3);
    for (int i = 0; i < meshCount; ++i) meshes["g" + std::to_string(i)] = r.chance(0.2) ? inlineMesh(r, f) : primitive(r, f);
    s["meshes"] = meshes;
    json objects = json::array();
    for (int i = r.integer(1, 3); i > 0; --i) {
        std::string mesh = "g" + std::to_string(r.integer(0, meshCount - 1));
        json o = {{"mesh", mesh}};
        const json& m = meshes[mesh];
        bool hasUvs = m.contains("uvs") || (m.contains("primitive") && m["primitive"] != "house");
        if (r.chance(0.85)) o["material"] = "m" + std::to_string(r.integer(1, int(materials.size())));
        json t = transform(r, f);
        if (!t.empty()) o["transform"] = t;
        std::string mode = shading;
        if (r.chance(0.3)) mode = r.pick(modes), o["shading"] = mode;
        f.insert("shading:" + mode);
        if (r.chance(0.5)) o["uv_mapping"] = uvMapping(r, f, hasUvs);
        if (r.chance(0.2)) {
            std::string cull = r.pick<std::string>({"back", "front"});
            o["cull"] = cull, f.insert("cull:" + cull);
        }
        if (r.chance(0.05)) o["visible"] = false, f.insert("visible:false");
        if (r.chance(0.2)) o["name"] = "o" + std::to_string(i), f.insert("object:name");
        objects.push_back(o);
    }
    s["objects"] = objects;
    addShadows(s, seed, f);
    addOutputFormat(s, seed, f);
    addTransparency(s, seed, f);
    addInstances(s, seed, f);
    out.scene = s;
    return out;
}

bool withinConformance(const json& scene) {
    if (scene.contains("output") && scene["output"].value("samples", 1) != 1) return false;
    if (scene.contains("textures"))
        for (const auto& [name, t] : scene["textures"].items())
            if (!t.is_object() || (t.value("filter", "trilinear") != "nearest" && t.value("filter", "trilinear") != "linear") || t.value("anisotropy", 1) != 1)
                return false;
    return true;
}

json shrink(json scene, const std::function<bool(const json&)>& fails) {
    // Candidate removals: every member below the top level's required keys, and every element of
    // objects, lights and an object's instances; the first that keeps the scene valid and failing is taken, then again.
    auto candidates = [](const json& s) {
        std::vector<json::json_pointer> out;
        std::function<void(const json&, const json::json_pointer&)> walk = [&](const json& v, const json::json_pointer& at) {
            if (v.is_object())
                for (auto& [k, child] : v.items()) {
                    auto p = at / k;
                    if (!(at.empty() && (k == "version" || k == "meshes" || k == "objects"))) out.push_back(p);
                    walk(child, p);
                }
            // Format 1.2's instances one by one too (the last one's removal, an empty array, is a 422).
            if (v.is_array() && (at.to_string() == "/objects" || at.to_string() == "/lights" || (!at.empty() && at.back() == "instances")))
                for (size_t i = v.size(); i-- > 0;) {
                    out.push_back(at / i);
                    walk(v[i], at / i);
                }
        };
        walk(s, json::json_pointer());
        return out;
    };
    for (bool changed = true; changed;) {
        changed = false;
        for (const auto& p : candidates(scene)) {
            json trial = scene;
            json& parent = trial.at(p.parent_pointer());
            if (parent.is_array())
                parent.erase(size_t(std::stoul(p.back())));
            else
                parent.erase(p.back());
            if (!parseScene(trial.dump()).ok() || !fails(trial)) continue;
            scene = std::move(trial);
            changed = true;
            break;
        }
    }
    return scene;
}

} // namespace trompe::reference
