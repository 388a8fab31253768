// Writes the visible surface's view depth and object number (index + 1; 0 is the background),
// with WRITE_NORMAL its unit normal in view space after the two-sided flip, as 0.5 + 0.5·N, and
// with WRITE_UV (format 1.2's uv buffer) the fractions of the mapping's (u′, v′) before any wrap.

in float vViewDepth;
#ifdef WRITE_NORMAL
#ifdef FACE_NORMAL
flat in vec3 vNormal; // view space
#else
in vec3 vNormal; // view space
#endif
#endif

uniform int uObject;

#ifdef WRITE_UV
layout(location = 3) out vec4 outUv;
#endif
#ifdef ALPHA_MASK
// Format 1.2's mask: the colour pass's alpha (scene.frag), so that a discarded sample has no ids.
uniform float uOpacity;
uniform float uAlphaCutoff;
#ifdef HAS_VERTEX_COLORS
in float vColorAlpha;
#endif
#endif

layout(location = 0) out float outViewDepth;
layout(location = 1) out int outObject;
#ifdef WRITE_NORMAL
layout(location = 2) out vec4 outNormal;
#endif

void main() {
#ifdef ALPHA_MASK
    float a = uOpacity;
#ifdef HAS_VERTEX_COLORS
    a *= vColorAlpha;
#endif
#if defined(HAS_TEXTURE) && (defined(COMBINE_MODULATE) || defined(COMBINE_REPLACE))
    a *= sampleTexture().a;
#endif
    if (a < uAlphaCutoff) discard;
#endif
    outViewDepth = vViewDepth;
    outObject = uObject;
#ifdef WRITE_NORMAL
    vec3 N = normalize(vNormal);
    if (!gl_FrontFacing) N = -N;
    // 0.5 + 0.5·N into a 16-bit unorm target: GL's conversion is the format's ⌊65535·x + ½⌋.
    outNormal = vec4(0.5 + 0.5 * N, 0.0);
#endif
#ifdef WRITE_UV
#ifdef MAPPING_FRAGMENT
    vec2 uv = mapUv(vObjectPosition - uMappingCenter, vFaceNormal);
#else
    vec2 uv = vUv;
#endif
    // u′ − ⌊u′⌋ is exact in float; B = 1 marks an object (the background is cleared to 0).
    outUv = vec4(fract(uv * uUvScale + uUvOffset), 1.0, 0.0);
#endif
}
