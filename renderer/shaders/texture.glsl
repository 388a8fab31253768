// The colour texture's sample at a fragment (SCENE-FORMAT.md, texture mapping), shared by the
// colour pass and the object-depth pass (which needs its alpha under mask): the mesh's uvs or the
// mapping per vertex, interpolated, or the mapping per fragment (mapping.glsl), then scale and
// offset; LOD from seam-free derivatives.
#if defined(HAS_TEXTURE) || defined(WRITE_UV)
#define MAPPING_INPUTS
#endif
#ifdef MAPPING_INPUTS
in vec2 vUv;
in vec3 vObjectPosition;
flat in vec3 vFaceNormal;
uniform vec2 uUvScale;
uniform vec2 uUvOffset;
uniform vec3 uMappingCenter; // relative to the mesh origin
#endif
#ifdef HAS_TEXTURE
uniform sampler2D uTexture;

vec4 sampleTexture() {
#ifdef MAPPING_FRAGMENT
    vec2 uv = mapUv(vObjectPosition - uMappingCenter, vFaceNormal);
    vec2 dx = dFdx(uv), dy = dFdy(uv);
#if defined(MAPPING_CYLINDRICAL) || defined(MAPPING_SPHERICAL)
    // Seam-free derivatives: the smaller of those of u and of fract(u + ½), so the u = 0/1 column
    // samples the same mip level as any other (SCENE-FORMAT.md, evaluate "fragment").
    float u2 = fract(uv.x + 0.5);
    float dx2 = dFdx(u2), dy2 = dFdy(u2);
    if (abs(dx2) < abs(dx.x)) dx.x = dx2;
    if (abs(dy2) < abs(dy.x)) dy.x = dy2;
#endif
    return textureGrad(uTexture, uv * uUvScale + uUvOffset, dx * uUvScale, dy * uUvScale);
#else
    return texture(uTexture, vUv * uUvScale + uUvOffset);
#endif
}
#endif
