// One vertex of an object: eye-relative world position, and per-vertex lighting for gouraud and flat.

layout(location = 0) in vec3 aPosition;
layout(location = 1) in vec3 aNormal;
layout(location = 2) in vec4 aColor;      // vertex colour, (1,1,1,1) when the mesh has none
#ifdef FACE_ATTRIBUTES
layout(location = 3) in vec3 aFaceNormal; // object space, the same on the triangle's three vertices
layout(location = 4) in vec3 aCentroid;   // object space (not "centroid": a GLSL keyword)
#endif

#ifdef HAS_TEXTURE
layout(location = 5) in vec2 aUv; // the mesh's uvs, or the mapping evaluated per vertex
out vec2 vUv;
out vec3 vObjectPosition;  // relative to the mesh origin, for per-fragment mapping
flat out vec3 vFaceNormal; // object space, for box and cylindrical caps
#endif

#ifdef INSTANCED
// Format 1.2's instances: each draw's own transforms, per instance (MeshUpload.h, InstanceRun).
layout(location = 6) in mat4 aModelFromEye;  // locations 6 to 9
layout(location = 10) in mat3 aNormalMatrix; // 10 to 12
#define uModelFromEye aModelFromEye
#define uNormalMatrix aNormalMatrix
#else
uniform mat4 uModelFromEye; // object → eye-relative world
uniform mat3 uNormalMatrix; // inverse transpose of the model's 3×3
#endif
uniform mat4 uViewProjection; // eye-relative world → clip
#if defined(HAS_SHADOWS) && !defined(SHADING_GOURAUD) && !defined(SHADING_FLAT)
out vec3 vShadowPoint; // normalised world (shadow.glsl), for the fragment's ray
#endif

out vec3 vPosition;
out vec3 vNormal;
#ifdef EXTRA_BUFFERS
// Format 1.1's extra buffers written by this pass itself (single-sample colour): what the
// single-sample pass (objectDepth.vert) computes, from the same position.
out float vViewDepth;
#ifdef WRITE_NORMAL
uniform mat3 uViewRotation; // world → view
#ifdef SHADING_FLAT
flat out vec3 vBufferNormal; // view space: flat objects give their face normal
#else
out vec3 vBufferNormal; // view space: the unit vertex normal, rotated, then interpolated
#endif
#endif
#endif
#ifdef HAS_VERTEX_COLORS
out vec3 vColor;
#if defined(ALPHA_MASK) || defined(ALPHA_BLEND)
out float vColorAlpha; // format 1.2's alpha, interpolated as the colour is
#endif
#endif
#ifdef SHADING_GOURAUD
out vec3 vBaseFront;
out vec3 vSpecularFront;
out vec3 vBaseBack;
out vec3 vSpecularBack;
#endif
#ifdef SHADING_FLAT
// Lighting at the centroid with the face normal: identical on all three vertices, passed flat,
// so every pixel of a triangle gets one lit colour.
flat out vec3 vFlatAmbient;
flat out vec3 vFlatDiffuse;
flat out vec3 vFlatSpecular;
flat out vec3 vFlatAmbientBack;
flat out vec3 vFlatDiffuseBack;
flat out vec3 vFlatSpecularBack;
#endif

void main() {
    vec4 world = uModelFromEye * vec4(aPosition, 1.0);
    vPosition = world.xyz;
    vNormal = normalize(uNormalMatrix * aNormal);
#ifdef HAS_VERTEX_COLORS
    vec3 vertexColor = aColor.rgb;
    vColor = vertexColor;
#if defined(ALPHA_MASK) || defined(ALPHA_BLEND)
    vColorAlpha = aColor.a;
#endif
#else
    // A constant, not an interpolated 1.0 that perspective division could leave at 0.99999994.
    const vec3 vertexColor = vec3(1.0);
#endif
    gl_Position = uViewProjection * world;
#ifdef EXTRA_BUFFERS
    vViewDepth = dot(world.xyz, uViewDirection);
#ifdef WRITE_NORMAL
#ifdef SHADING_FLAT
    vBufferNormal = uViewRotation * normalize(uNormalMatrix * aFaceNormal);
#else
    vBufferNormal = uViewRotation * vNormal;
#endif
#endif
#endif
#ifdef HAS_TEXTURE
    vUv = aUv;
    vObjectPosition = aPosition;
#ifdef FACE_ATTRIBUTES
    vFaceNormal = aFaceNormal;
#else
    vFaceNormal = vec3(0.0);
#endif
#endif
#if defined(HAS_SHADOWS) && !defined(SHADING_GOURAUD) && !defined(SHADING_FLAT)
    vShadowPoint = (uShadowFromObject * vec4(aPosition, 1.0)).xyz;
#endif
#ifdef SHADING_GOURAUD
#ifdef HAS_SHADOWS
    shadowPoint = (uShadowFromObject * vec4(aPosition, 1.0)).xyz;
#endif
    LightSums front = lightAt(vPosition, vNormal);
    LightSums back = lightAt(vPosition, -vNormal);
    vBaseFront = baseColor(front, vertexColor);
    vSpecularFront = specularColor(front);
    vBaseBack = baseColor(back, vertexColor);
    vSpecularBack = specularColor(back);
#endif
#ifdef SHADING_FLAT
    vec3 faceCentre = (uModelFromEye * vec4(aCentroid, 1.0)).xyz;
    vec3 faceNormal = normalize(uNormalMatrix * aFaceNormal);
#ifdef HAS_SHADOWS
    shadowPoint = (uShadowFromObject * vec4(aCentroid, 1.0)).xyz;
#endif
    LightSums front = lightAt(faceCentre, faceNormal);
    LightSums back = lightAt(faceCentre, -faceNormal);
    vFlatAmbient = front.ambient;
    vFlatDiffuse = front.diffuse;
    vFlatSpecular = specularColor(front);
    vFlatAmbientBack = back.ambient;
    vFlatDiffuseBack = back.diffuse;
    vFlatSpecularBack = specularColor(back);
#endif
}
