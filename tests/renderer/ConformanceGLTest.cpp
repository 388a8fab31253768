// The format's combinations against the CPU reference by the Conformance rule (support/SceneSupport.h):
// each case names what it pins; every shading mode meets every light type and a material option.
#include "renderer/Geometry.h"

#include "reference/ReferenceRenderer.h"
#include "support/GLFixture.h"
#include "support/SceneSupport.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

using namespace trompe;
using trompe::testing::conformance;
using trompe::testing::sceneFrom;

namespace {

std::string numbers(const std::vector<float>& v) {
    std::string s;
    for (size_t i = 0; i < v.size(); ++i) s += (i ? "," : "") + std::to_string(v[i]);
    return s;
}

// A 24×12 sphere as an inline mesh with a vertex colour per vertex (a colour field over the
// position), RGB and in [0, 1], so that vertex colours meet every mode.
std::string colouredSphere() {
    Primitive p;
    p.kind = PrimitiveKind::Sphere, p.slices = 24, p.stacks = 12;
    MeshData m = tessellate(p);
    std::vector<float> colours;
    for (size_t v = 0; v < m.vertexCount(); ++v) {
        float x = m.positions[3 * v], y = m.positions[3 * v + 1], z = m.positions[3 * v + 2];
        colours.insert(colours.end(), {0.6f + 0.4f * x, 0.55f + 0.45f * y, 0.5f + 0.3f * z});
    }
    std::string indices;
    for (size_t i = 0; i < m.indices.size(); ++i) indices += (i ? "," : "") + std::to_string(m.indices[i]);
    return R"({"positions": [)" + numbers(m.positions) + R"(], "normals": [)" + numbers(m.normals) + R"(], "indices": [)" + indices + R"(], "colors": [)" +
           numbers(colours) + "]}";
}

struct Case {
    std::string name, json;
    size_t minPixels;         // compared pixels: a floor ~10 % under what was measured (160², e.g. 4,556 on the default sphere)
    bool oneTriangle = false; // compare only inside single triangles (flat: colours jump at edges)
};

void PrintTo(const Case& c, std::ostream* os) {
    *os << c.name;
}

std::string scene(const std::string& members, const std::string& output = "") {
    return R"({"version": 1, "output": {"width": 160, "height": 160)" + output + "}, " + members + "}";
}

std::vector<Case> namedCases() {
    const std::string sphere = colouredSphere();
    return {
        {"toon_under_blinn: the highlight term follows specular_model",
         scene(R"("shading": "toon", "specular_model": "blinn", "lights": [{"type": "point", "position": [2, 3, 4]}],
             "materials": {"m": {"diffuse": [0.2, 0.5, 0.9], "shininess": 12, "toon": {"highlight_threshold": 0.8, "threshold": 0.35, "outline_width": 0}}},
             "meshes": {"s": {"primitive": "sphere"}}, "objects": [{"mesh": "s", "material": "m"}])"),
         4000},
        {"toon_vertex_colours: vertex colours multiply the diffuse and the default shadow band, not the highlight",
         scene(R"("shading": "toon", "lights": [{"type": "directional", "direction": [-1, -1, -1]}],
             "materials": {"m": {"diffuse": [0.9, 0.8, 0.7], "toon": {"highlight_threshold": 0.95, "outline_width": 0}}},
             "meshes": {"s": )" +
               sphere + R"(}, "objects": [{"mesh": "s", "material": "m"}])"),
         4000},
        {"toon_vertex_colours_explicit_shadow: and an explicit shadow",
         scene(R"("shading": "toon", "lights": [{"type": "spot", "position": [0, 0, 4], "direction": [0, 0, -1], "cutoff": 14, "exponent": 2}],
             "materials": {"m": {"diffuse": [0.9, 0.8, 0.7], "toon": {"shadow": [0.3, 0.1, 0.5], "threshold": 0.2, "outline_width": 0}}},
             "meshes": {"s": )" +
               sphere + R"(}, "objects": [{"mesh": "s", "material": "m"}])"),
         4000},
        {"normals_in_srgb: the normals mode is never sRGB-encoded",
         scene(R"("shading": "normals",
             "camera": {"eye": [2, 3, 4], "target": [0, 0, 0]}, "meshes": {"t": {"primitive": "torus", "tube": 0.4}, "c": {"primitive": "cube", "size": 0.8}},
             "objects": [{"mesh": "t"}, {"mesh": "c", "transform": {"rotate": {"axis": [1, 1, 0], "angle": 30}}}])",
               R"(, "color_space": "srgb")"),
         4500},
        {"light_colour_defaults: every light's colour is [1,1,1], ambient included",
         scene(
             R"("lights": [{"type": "ambient"}, {"type": "directional", "direction": [1, -1, -1]}, {"type": "point", "position": [-3, 1, 2], "attenuation": [1, 0.3, 0]},
             {"type": "spot", "position": [0, 3, 3], "direction": [0, -1, -1], "cutoff": 20}],
             "materials": {"m": {"diffuse": [0.3, 0.25, 0.2], "ambient": [0.08, 0.05, 0.1], "specular": [0.3, 0.3, 0.3], "shininess": 20}},
             "meshes": {"s": {"primitive": "sphere"}}, "objects": [{"mesh": "s", "material": "m"}])"),
         4000},
        {"flat_vertex_colours: light sums per triangle, Kd and Ka per pixel",
         scene(R"("shading": "flat", "lights": [{"type": "ambient", "color": [0.3, 0.3, 0.3]}, {"type": "point", "position": [2, 2, 4]}],
             "materials": {"m": {"diffuse": [0.7, 0.7, 0.7], "specular": [0.5, 0.5, 0.5]}},
             "meshes": {"s": )" +
               sphere + R"(}, "objects": [{"mesh": "s", "material": "m"}])"),
         1000, true},
        {"gouraud_vertex_colours: per-vertex colours lit per vertex",
         scene(R"("shading": "gouraud", "materials": {"m": {"specular": [0.6, 0.6, 0.6], "shininess": 8}},
             "meshes": {"s": )" +
               sphere + R"(}, "objects": [{"mesh": "s", "material": "m"}])"),
         4000},
        {"back_faces_flat_and_gouraud: the inside of an open cylinder is lit two-sided",
         scene(R"("camera": {"eye": [0, 2.2, 1.2], "target": [0, 0, 0]}, "lights": [{"type": "point", "position": [0, 0.5, 0]}],
             "materials": {"m": {"diffuse": [0.8, 0.6, 0.3], "specular": [0.4, 0.4, 0.4]}},
             "meshes": {"c": {"primitive": "cylinder", "caps": false, "slices": 24}},
             "objects": [{"mesh": "c", "material": "m", "shading": "flat"}, {"mesh": "c", "material": "m", "shading": "gouraud", "transform": {"translate": [0, 0, -3]}}])"),
         1000, true},
        {"emission_small: an emission of 0.02 shows",
         scene(
             R"("lights": [], "materials": {"m": {"emission": [0.02, 0.012, 0.03]}}, "meshes": {"s": {"primitive": "sphere"}}, "objects": [{"mesh": "s", "material": "m"}])"),
         4000},
        {"srgb_texture: texels decoded from sRGB, the output encoded",
         scene(R"("camera": {"eye": [0, 0, 3.2]},
             "textures": {"t": {"source": {"texels": {"width": 2, "height": 2, "rgba8": [250, 20, 20, 255, 20, 200, 20, 255, 30, 30, 230, 255, 128, 128, 128, 255]}}, "filter": "nearest"}},
             "materials": {"m": {"texture": "t", "specular": [0.3, 0.3, 0.3]}}, "meshes": {"p": {"primitive": "cube"}},
             "objects": [{"mesh": "p", "material": "m", "transform": {"rotate": {"axis": [1, 1, 0], "angle": 35}}}])",
               R"(, "color_space": "srgb")"),
         6000},
        {"primitive_compute_normals: compute_normals on a primitive replaces its normals (the reference once kept them)",
         scene(R"("camera": {"eye": [2, 1.5, 3]}, "lights": [{"type": "directional", "direction": [-0.3, -1, -0.5]}],
             "materials": {"m": {"specular": [0.4, 0.4, 0.4], "shininess": 16}},
             "meshes": {"smooth": {"primitive": "cube", "compute_normals": true}, "creased": {"primitive": "torus", "slices": 12, "stacks": 6, "compute_normals": true, "normal_weighting": "area", "crease_angle": 40}},
             "objects": [{"mesh": "smooth", "material": "m"}, {"mesh": "creased", "material": "m", "transform": {"translate": [0, 0, -2.5]}}])"),
         4000},
        {"clipping_auto_near_far: a sphere cut by a given near plane, the rest auto",
         scene(R"("camera": {"eye": [0, 0, 2.2], "near": 1.4}, "materials": {"m": {"specular": [0.5, 0.5, 0.5]}},
             "meshes": {"s": {"primitive": "sphere"}}, "objects": [{"mesh": "s", "material": "m", "shading": "normals"}, {"mesh": "s", "material": "m", "transform": {"translate": [0, 0, -6], "scale": 3}}])"),
         2400},
    };
}

// Every shading mode × every light type (one light each, with its options), each meeting one
// material option in turn.
std::vector<Case> sweepCases() {
    const std::vector<std::string> modes = {"flat", "gouraud", "phong", "toon", "unlit", "normals"};
    const std::vector<std::string> lights = {
        R"({"type": "directional", "direction": [-1, -2, -1.5], "color": [0.9, 1, 0.8], "ambient": [0.1, 0.1, 0.1]})",
        R"({"type": "point", "position": [2, 2, 3], "attenuation": [0.5, 0.2, 0.05], "color": [1.5, 1.4, 1.2]})",
        R"({"type": "spot", "position": [0, 2.5, 2.5], "direction": [0, -1, -1], "cutoff": 25, "exponent": 4})",
        R"({"type": "point", "position": [0.5, 0.5, 0], "space": "view", "color": [0.8, 0.8, 0.8]})",
    };
    const std::vector<std::string> materials = {
        R"({"diffuse": [0.7, 0.4, 0.2], "specular": [0.8, 0.8, 0.8], "shininess": 40})",
        R"({"diffuse": [0.3, 0.6, 0.8], "specular": [0.5, 0.5, 0.5], "shininess": 0, "emission": [0.05, 0, 0.05], "ambient": [0.2, 0.1, 0]})",
        R"({"diffuse": [0.9, 0.9, 0.9], "specular": [0.4, 0.4, 0.4], "texture": "g", "combine": "blend", "blend_color": [0.1, 0.2, 0.9]})",
        R"({"diffuse": [0.5, 0.8, 0.5], "specular": [1, 1, 1], "shininess": 5, "vertex_colors": "ignore", "toon": {"outline_width": 0}})",
    };
    std::vector<Case> cases;
    for (size_t m = 0; m < modes.size(); ++m)
        for (size_t l = 0; l < lights.size(); ++l) {
            size_t k = (m + l) % materials.size();
            std::string material = materials[k];
            if (material.find("toon") == std::string::npos) material.insert(material.size() - 1, R"(, "toon": {"outline_width": 0})");
            cases.push_back({modes[m] + "_x_light" + std::to_string(l) + "_x_material" + std::to_string(k),
                             scene(R"("shading": ")" + modes[m] + R"(", "specular_model": ")" + (l % 2 ? "blinn" : "phong") + R"(", "separate_specular": )" +
                                   (k == 2 ? "false" : "true") + R"(, "camera": {"eye": [1.5, 1.8, 3.6], "target": [0, 0.2, 0]},
                                   "lights": [{"type": "ambient", "color": [0.15, 0.15, 0.15]}, )" +
                                   lights[l] + R"(], "textures": {"g": {"source": {"uv_grid": {"size": [64, 64]}}, "filter": "nearest"}},
                                   "materials": {"m": )" +
                                   material +
                                   R"(}, "meshes": {"t": {"primitive": "torus", "slices": 32, "stacks": 16, "tube": 0.35}, "h": {"primitive": "house"}},
                                   "objects": [{"mesh": "t", "material": "m", "transform": {"rotate": {"axis": [1, 0, 0], "angle": 60}}},
                                               {"mesh": "h", "material": "m", "transform": {"translate": [0, -0.6, -2.5], "scale": 0.8}}])"),
                             modes[m] == "flat" ? 2000u : 3000u, modes[m] == "flat"});
        }
    return cases;
}

} // namespace

class ConformanceGLTest : public trompe::testing::GLFixture, public ::testing::WithParamInterface<Case> {};

TEST_P(ConformanceGLTest, MatchesTheReferenceWithinOneLevel) {
    const Case& c = GetParam();
    Scene s = sceneFrom(c.json);
    Image gl = render(s);
    reference::Result ref = reference::render(s);
    auto m = conformance(gl, ref, c.oneTriangle);
    EXPECT_GE(m.pixels, c.minPixels) << c.name << ": too few pixels compared";
    EXPECT_EQ(m.over, 0u) << c.name << ": " << m.over << " of " << m.pixels << " pixels off by more than 1 level (worst " << m.worst << " beyond the range)";
    // Ties are rare (at most 1.2 % measured: the torus's vertex rows lie exactly on uv_grid texel
    // boundaries): the rule's exemption must not swallow the comparison.
    EXPECT_LE(m.ties, m.pixels / 40) << c.name << ": ties are rare";
}

INSTANTIATE_TEST_SUITE_P(Named, ConformanceGLTest, ::testing::ValuesIn(namedCases()),
                         [](const auto& info) { return info.param.name.substr(0, info.param.name.find(':')); });
INSTANTIATE_TEST_SUITE_P(Sweep, ConformanceGLTest, ::testing::ValuesIn(sweepCases()), [](const auto& info) { return info.param.name; });
