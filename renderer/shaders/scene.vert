// One vertex of an object: eye-relative world position, and per-vertex lighting for gouraud and flat.

layout(location = 0) in vec3 aPosition;
layout(location = 1) in vec3 aNormal;
layout(location = 2) in vec4 aColor;      // vertex colour, (1,1,1,1) when the mesh has none
#ifdef SHADING_FLAT
layout(location = 3) in vec3 aFaceNormal; // object space, the same on the triangle's three vertices
layout(location = 4) in vec3 aCentroid;   // object space
#endif

uniform mat4 uModelFromEye; // object → eye-relative world
uniform mat3 uNormalMatrix; // inverse transpose of the model's 3×3
uniform mat4 uViewProjection; // eye-relative world → clip

out vec3 vPosition;
out vec3 vNormal;
out vec3 vColor;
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
    vColor = aColor.rgb;
    gl_Position = uViewProjection * world;
#ifdef SHADING_GOURAUD
    LightSums front = lightAt(vPosition, vNormal);
    LightSums back = lightAt(vPosition, -vNormal);
    vBaseFront = baseColor(front, vColor);
    vSpecularFront = specularColor(front);
    vBaseBack = baseColor(back, vColor);
    vSpecularBack = specularColor(back);
#endif
#ifdef SHADING_FLAT
    vec3 centroid = (uModelFromEye * vec4(aCentroid, 1.0)).xyz;
    vec3 faceNormal = normalize(uNormalMatrix * aFaceNormal);
    LightSums front = lightAt(centroid, faceNormal);
    LightSums back = lightAt(centroid, -faceNormal);
    vFlatAmbient = front.ambient;
    vFlatDiffuse = front.diffuse;
    vFlatSpecular = specularColor(front);
    vFlatAmbientBack = back.ambient;
    vFlatDiffuseBack = back.diffuse;
    vFlatSpecularBack = specularColor(back);
#endif
}
