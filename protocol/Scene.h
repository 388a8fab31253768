// Plain structs for a Trompe scene (docs/scene-format.md, version 1 with the 1.1 additions), defaults applied.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace trompe {

using Vec2 = std::array<double, 2>;
using Vec3 = std::array<double, 3>;
using Vec4 = std::array<double, 4>;
using Mat4 = std::array<double, 16>; // column-major

enum class ColorSpace { Linear, Srgb };
enum class PngCompression { Fast, Default, Small };
// The images a render produces (format 1.1, output.buffers, and 1.2's uv); every one but colour is
// a 16-bit PNG.
enum class Buffer { Color, Depth, Normal, ObjectId, Uv };
const char* bufferName(Buffer buffer); // "color", "depth", "normal", "object_id", "uv"

struct Output {
    int width = 512;
    int height = 512;
    int samples = 1;
    Vec4 background{0, 0, 0, 1};
    int channels = 4;
    ColorSpace colorSpace = ColorSpace::Linear;
    PngCompression pngCompression = PngCompression::Fast;
    std::vector<Buffer> buffers{Buffer::Color}; // in the order asked, each at most once
    int bitDepth = 8;                           // format 1.2: the colour image's, 8 or 16

    bool wants(Buffer buffer) const;
};

enum class CameraType { Perspective, Orthographic };

struct Camera {
    CameraType type = CameraType::Perspective;
    Vec3 eye{0, 0, 5};
    Vec3 target{0, 0, 0};
    Vec3 up{0, 1, 0};
    double fovY = 45;           // perspective only, degrees
    double height = 2;          // orthographic only, world units
    std::optional<double> near; // nullopt = "auto"
    std::optional<double> far;  // nullopt = "auto"
};

// One camera of a scene (format 1.1, views); a scene without views is one named "default".
struct View {
    std::string name;
    Camera camera;
};

enum class ShadingMode { Flat, Gouraud, Phong, Toon, Unlit, Normals };
enum class SpecularModel { Phong, Blinn };
enum class LightType { Ambient, Directional, Point, Spot };

struct Light {
    LightType type = LightType::Point;
    Vec3 color{1, 1, 1};
    Vec3 position{0, 0, 0};
    Vec3 direction{0, 0, -1}; // normalised by the parser
    Vec3 attenuation{1, 0, 0};
    double cutoff = 90;  // spot half-angle, degrees
    double exponent = 0; // spot exponent
    Vec3 ambient{0, 0, 0};
    bool enabled = true;
    bool viewSpace = false; // position/direction given in view space
    bool shadows = false;   // format 1.2: diffuse and specular multiplied by a ray cast's visibility
};

enum class Combine { Modulate, Replace, Blend, Decal };
enum class VertexColors { Multiply, Ignore };

struct Toon {
    std::optional<Vec3> shadow; // default: diffuse × 0.4
    double threshold = 0.5;
    Vec3 highlight{1, 1, 1};
    double highlightThreshold = 0.9;
    Vec3 outline{0, 0, 0};
    int outlineWidth = 2;
};

enum class Wrap { Repeat, MirroredRepeat, Clamp, ClampToBorder };
enum class Filter { Nearest, Linear, Trilinear };

// A texture's texels before decoding: exactly one source.
struct ImageSource {
    std::string dataUri; // data:image/png|jpeg;base64,...
    std::string bytes;   // or the file's bytes, when an embedded source was resolved (assets/MeshImport)
};
// The base-colour texture a mesh file carries (glTF baseColorTexture, OBJ/MTL map_Kd). Resolved
// into an ImageSource when the mesh file is read; decoded by the same path as any image.
struct EmbeddedSource {
    std::string mesh;                    // a key of meshes, a gltf or obj file
    std::optional<std::string> material; // the file's material; omitted: its only textured one
};
struct TexelSource {
    int width = 0, height = 0;
    std::vector<uint8_t> rgba8; // row 0 first (t = 0)
};
struct CheckerSource {
    int width = 256, height = 256;
    int cellsX = 8, cellsY = 8;
    Vec3 color0{1, 1, 1}, color1{0.1, 0.1, 0.1};
};
struct UvGridSource {
    int width = 256, height = 256;
};

struct Texture {
    std::variant<ImageSource, TexelSource, CheckerSource, UvGridSource, EmbeddedSource> source;
    Wrap wrapS = Wrap::Repeat, wrapT = Wrap::Repeat;
    Vec4 borderColor{0, 0, 0, 1};
    Filter filter = Filter::Trilinear;
    double anisotropy = 1;
};

// Format 1.2's alpha modes (glTF's alphaMode): the fragment's alpha ignored, cut at alpha_cutoff,
// or composited over what is behind.
enum class AlphaMode { Opaque, Mask, Blend };

struct Material {
    Vec3 diffuse{0.8, 0.8, 0.8};
    std::optional<Vec3> ambient; // default: diffuse
    Vec3 specular{0, 0, 0};
    double shininess = 32;
    Vec3 emission{0, 0, 0};
    std::optional<std::string> texture;
    Combine combine = Combine::Modulate;
    Vec3 blendColor{1, 1, 1};
    VertexColors vertexColors = VertexColors::Multiply;
    Toon toon;
    // Format 1.2's transparency: alpha = opacity · vertex alpha · texture alpha (SCENE-FORMAT.md).
    AlphaMode alphaMode = AlphaMode::Opaque;
    double opacity = 1;
    double alphaCutoff = 0.5; // read under mask only; given with another mode it is ignored, as glTF does
    // ambient and toon.shadow, when omitted, follow diffuse: resolveMaterial (Resolve.h) says how.
};

enum class PrimitiveKind { Sphere, Cylinder, Cone, Cube, Plane, Torus, House };

struct Primitive {
    PrimitiveKind kind = PrimitiveKind::Sphere;
    double radius = 1;    // sphere, cylinder, cone, torus (R)
    double height = 2;    // cylinder, cone
    double size = 2;      // cube, plane
    double tube = 0.25;   // torus
    int slices = 64;      // sphere, cylinder, cone, torus
    int stacks = 32;      // sphere, torus
    int subdivisions = 1; // plane
    bool caps = true;     // cylinder, cone
};

struct InlineMesh {
    std::vector<double> positions; // xyz per vertex; double, so that meshes far from the origin keep their shape
    std::vector<uint32_t> indices; // empty: plain triangle list
    std::vector<float> normals;    // empty or xyz per vertex, normalised
    std::vector<float> uvs;        // empty or uv per vertex
    std::vector<float> colors;     // empty or RGBA per vertex (RGB input gets alpha 1)
};

enum class MeshFileFormat { Obj, Gltf, Ply, Stl };

struct MeshFile {
    MeshFileFormat format = MeshFileFormat::Obj;
    std::string data;
    // The files an OBJ names (mtllib, map_Kd), by the names it uses, each as data is: nothing
    // else is ever opened.
    std::map<std::string, std::string> files;
};

enum class NormalWeighting { Uniform, Area, Angle };

struct Mesh {
    std::variant<Primitive, InlineMesh, MeshFile> source;
    std::optional<bool> computeNormals; // nullopt: true exactly when the mesh has no normals (resolveMesh)
    NormalWeighting normalWeighting = NormalWeighting::Uniform;
    double creaseAngle = 180;
};

enum class UvMappingType { Given, Planar, Cylindrical, Spherical, Box };
enum class Axis { X, Y, Z };
enum class MappingCenter { Bbox, Centroid, Point };

struct UvMapping {
    UvMappingType type = UvMappingType::Given;
    bool typeGiven = false; // "type" omitted: the type in effect depends on the mesh (resolve, Resolve.h)
    Axis axis = Axis::Y;
    MappingCenter center = MappingCenter::Bbox;
    Vec3 centerPoint{0, 0, 0};
    bool perVertex = false; // evaluate: "vertex"
    Vec2 scale{1, 1};
    Vec2 offset{0, 0};
};

enum class Cull { None, Back, Front };

struct Object {
    std::optional<std::string> name; // 1..64 of A-Z a-z 0-9 _ . -, unique among the objects; changes no pixel
    std::string mesh;
    std::optional<std::string> material;
    Mat4 transform{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    std::optional<ShadingMode> shading; // nullopt: the scene's
    std::optional<UvMapping> uvMapping;
    Cull cull = Cull::None;
    bool cullGiven = false; // "cull" written: no automatic culling (the renderer's, FramePlan.h)
    bool visible = true;
    bool castShadows = true;    // format 1.2
    bool receiveShadows = true; // format 1.2
    // Format 1.2: the object drawn once per transform, in order, in place of `transform`; empty: once,
    // with `transform`.
    std::vector<Mat4> instances;

    size_t instanceCount() const { return instances.empty() ? 1 : instances.size(); }
    const Mat4& transformOf(size_t instance) const { return instances.empty() ? transform : instances[instance]; }
};

struct Scene {
    int version = 1;
    Output output;
    Camera camera;
    ShadingMode shading = ShadingMode::Phong;
    SpecularModel specularModel = SpecularModel::Phong;
    bool separateSpecular = true;
    std::vector<Light> lights;
    std::map<std::string, Material> materials;
    std::map<std::string, Texture> textures;
    std::map<std::string, Mesh> meshes;
    std::vector<Object> objects;
    std::vector<View> views; // empty: "views" not given, the one view is "default" with `camera`

    // The views to render, in order: `views`, or {"default", camera}.
    std::vector<View> renderedViews() const;
    // More than one image: several views, or buffers other than ["color"] (no image/png answer).
    bool severalImages() const;
    // Format 1.2: a visible object's material is blend (its colour frame is composited).
    bool blends() const;
    const Material& materialOf(const Object& object) const;
};

// Limits the parser enforces beyond the format's own ranges; kept here so the
// renderer, the server and the docs quote one source.
struct Limits {
    static constexpr int maxImageSide = 8192;          // output.width and height; PNGs a comparison reads
    static constexpr size_t maxImagePixels = 16777216; // width × height
    static constexpr int maxLights = 16;
    static constexpr size_t maxViews = 64;
    static constexpr size_t maxObjectIds = 65534; // object_id is 16 bits and 0 is the background
    static constexpr size_t maxObjects = 100000;
    static constexpr size_t maxInstances = 1u << 20; // per object (format 1.2)
    static constexpr int maxSlices = 4096;
    static constexpr int maxStacks = 4096;
    static constexpr int maxSubdivisions = 4096;
    static constexpr size_t maxVertices = 16u << 20; // per inline mesh
    static constexpr size_t maxIndices = 48u << 20;  // per inline mesh
    static constexpr int maxTextures = 16;
    static constexpr int maxMeshFiles = 64; // files beside one OBJ
    static constexpr int maxTextureSide = 4096;
    static constexpr size_t maxTextureBytes = 64u << 20;   // decoded RGBA8
    static constexpr size_t maxSceneTriangles = 16u << 20; // distinct visible meshes, ~1.5 GB peak per worker
    // The GPU works in float: a scene drawn at 1e-30 or 1e30 units shades as at 1 (StressGLTest);
    // beyond, a float cannot hold its coordinates. Lengths (radius, size, scale, view height, ...)
    // must lie in [minLength, maxLength], coordinates within ±maxLength.
    static constexpr double minLength = 1e-30, maxLength = 1e30;
};

} // namespace trompe
