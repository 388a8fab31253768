// The single-sample pass at pixel centres (toon outlines; format 1.1's depth, normal and object id
// buffers): view depth and object number, with WRITE_NORMAL the shading normal, and with WRITE_UV
// (format 1.2's uv buffer) what the object's mapping needs.

layout(location = 0) in vec3 aPosition;
#if defined(FACE_NORMAL) || ((defined(WRITE_UV) || defined(HAS_TEXTURE)) && defined(FACE_ATTRIBUTES))
layout(location = 3) in vec3 aFaceNormal; // object space, the same on the triangle's three vertices
#endif
#ifdef WRITE_NORMAL
layout(location = 1) in vec3 aNormal;
#ifdef INSTANCED
layout(location = 10) in mat3 aNormalMatrix; // format 1.2's instances (scene.vert)
#define uNormalMatrix aNormalMatrix
#else
uniform mat3 uNormalMatrix; // inverse transpose of the model's 3×3
#endif
uniform mat3 uViewRotation; // world → view
#ifdef FACE_NORMAL
flat out vec3 vNormal; // view space: flat objects give their face normal
#else
out vec3 vNormal; // view space: the vertex normal renormalised and rotated, then interpolated
#endif
#endif
#if defined(HAS_TEXTURE) || defined(WRITE_UV)
#define MAPPING_INPUTS // what texture.glsl reads: the uv buffer's mapping, or a mask's texture
#endif
#if defined(ALPHA_MASK) && defined(HAS_VERTEX_COLORS)
layout(location = 2) in vec4 aColor;
out float vColorAlpha;
#endif
#ifdef MAPPING_INPUTS
layout(location = 5) in vec2 aUv; // the mesh's uvs, or the mapping evaluated per vertex
out vec2 vUv;
out vec3 vObjectPosition;  // relative to the mesh origin, for per-fragment mapping
flat out vec3 vFaceNormal; // object space: box faces and cylindrical caps
#endif

#ifdef INSTANCED
layout(location = 6) in mat4 aModelFromEye; // format 1.2's instances (scene.vert)
#define uModelFromEye aModelFromEye
#else
uniform mat4 uModelFromEye;
#endif
uniform mat4 uViewProjection;
uniform vec3 uViewDirection; // world, unit: view depth = (P − eye)·forward

out float vViewDepth;

void main() {
    vec4 world = uModelFromEye * vec4(aPosition, 1.0);
    vViewDepth = dot(world.xyz, uViewDirection);
#ifdef WRITE_NORMAL
#ifdef FACE_NORMAL
    vNormal = uViewRotation * normalize(uNormalMatrix * aFaceNormal);
#else
    vNormal = uViewRotation * normalize(uNormalMatrix * aNormal);
#endif
#endif
#if defined(ALPHA_MASK) && defined(HAS_VERTEX_COLORS)
    vColorAlpha = aColor.a;
#endif
#ifdef MAPPING_INPUTS
    vUv = aUv;
    vObjectPosition = aPosition;
#ifdef FACE_ATTRIBUTES
    vFaceNormal = aFaceNormal;
#else
    vFaceNormal = vec3(0.0);
#endif
#endif
    gl_Position = uViewProjection * world;
}
