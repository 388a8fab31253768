// Materials (with their toon block) and textures (every source, wrap, filter).
#include "Readers.h"

#include <algorithm>

namespace trompe::parsing {

namespace {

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

} // namespace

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
    ObjectReader r(p, v, ptr,
                   {"diffuse", "ambient", "specular", "shininess", "emission", "texture", "combine", "blend_color", "vertex_colors", "toon", "alpha_mode",
                    "opacity", "alpha_cutoff"});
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
    r.enumeration<AlphaMode>("alpha_mode", out.alphaMode, {{"opaque", AlphaMode::Opaque}, {"mask", AlphaMode::Mask}, {"blend", AlphaMode::Blend}});
    r.number("opacity", out.opacity, 0, 1);
    r.number("alpha_cutoff", out.alphaCutoff, 0, 1);
}

} // namespace trompe::parsing
