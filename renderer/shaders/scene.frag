// One fragment of an object: picks the side it faces, finishes the shading mode, clamps.

in vec3 vPosition;
in vec3 vNormal;
#if defined(HAS_SHADOWS) && !defined(SHADING_GOURAUD) && !defined(SHADING_FLAT)
in vec3 vShadowPoint;
#endif
#ifdef HAS_VERTEX_COLORS
in vec3 vColor;
#else
const vec3 vColor = vec3(1.0);
#endif
#ifdef SHADING_GOURAUD
in vec3 vBaseFront;
in vec3 vSpecularFront;
in vec3 vBaseBack;
in vec3 vSpecularBack;
#endif
#ifdef SHADING_FLAT
flat in vec3 vFlatAmbient;
flat in vec3 vFlatDiffuse;
flat in vec3 vFlatSpecular;
flat in vec3 vFlatAmbientBack;
flat in vec3 vFlatDiffuseBack;
flat in vec3 vFlatSpecularBack;
#endif

uniform mat3 uViewRotation; // world → view, for the normals mode
#ifdef SHADING_TOON
uniform float uToonThreshold;
uniform float uToonHighlightThreshold;
uniform vec3 uToonHighlight;
uniform vec3 uToonShadow;
#endif

layout(location = 0) out vec4 fragColor;

#ifdef EXTRA_BUFFERS
// Format 1.1's view depth, object number and normal, written beside the colour (single-sample
// frames), as objectDepth.frag writes them in a pass of their own.
in float vViewDepth;
uniform int uObject;
layout(location = 1) out float outViewDepth;
layout(location = 2) out int outObject;
#ifdef WRITE_NORMAL
#ifdef SHADING_FLAT
flat in vec3 vBufferNormal;
#else
in vec3 vBufferNormal;
#endif
layout(location = 3) out vec4 outNormal;
#endif
#endif

#ifdef HAS_TEXTURE
uniform vec3 uBlendColor;
vec4 texel; // the texture's sample at this fragment (texture.glsl), taken once in main
#endif

// Texture combine and specular (SCENE-FORMAT.md: with separate_specular, specular after combining).
vec3 finish(vec3 base, vec3 specular) {
#ifndef HAS_TEXTURE
    return base + specular;
#else
    vec4 T = texel;
#ifndef SEPARATE_SPECULAR
    base += specular;
    specular = vec3(0.0);
#endif
#if defined(COMBINE_REPLACE)
    return T.rgb;
#elif defined(COMBINE_BLEND)
    return base * (1.0 - T.rgb) + uBlendColor * T.rgb + specular;
#elif defined(COMBINE_DECAL)
    return base * (1.0 - T.a) + T.rgb * T.a + specular;
#else
    return base * T.rgb + specular;
#endif
#endif
}

#if defined(ALPHA_MASK) || defined(ALPHA_BLEND)
// Format 1.2's alpha: opacity · the vertex colour's alpha · the texture's where it is combined by
// modulate or replace.
uniform float uOpacity;
uniform float uAlphaCutoff;
#ifdef HAS_VERTEX_COLORS
in float vColorAlpha;
#endif
float fragmentAlpha() {
    float a = uOpacity;
#ifdef HAS_VERTEX_COLORS
    a *= vColorAlpha;
#endif
#if defined(HAS_TEXTURE) && (defined(COMBINE_MODULATE) || defined(COMBINE_REPLACE))
    a *= texel.a;
#endif
    return a;
}
#endif

void main() {
    vec3 color;
#ifdef HAS_TEXTURE
    texel = sampleTexture();
#endif
#if defined(HAS_SHADOWS) && !defined(SHADING_GOURAUD) && !defined(SHADING_FLAT)
    shadowPoint = vShadowPoint;
#endif
#if defined(SHADING_PHONG) || defined(SHADING_NORMALS) || defined(SHADING_TOON)
    vec3 N = normalize(vNormal);
    if (!gl_FrontFacing) N = -N;
#endif
#if defined(SHADING_PHONG)
    LightSums s = lightAt(vPosition, N);
    color = finish(baseColor(s, vColor), specularColor(s));
#elif defined(SHADING_GOURAUD)
    color = finish(gl_FrontFacing ? vBaseFront : vBaseBack, gl_FrontFacing ? vSpecularFront : vSpecularBack);
#elif defined(SHADING_FLAT)
    LightSums s;
    s.ambient = gl_FrontFacing ? vFlatAmbient : vFlatAmbientBack;
    s.diffuse = gl_FrontFacing ? vFlatDiffuse : vFlatDiffuseBack;
    color = finish(baseColor(s, vColor), gl_FrontFacing ? vFlatSpecular : vFlatSpecularBack);
#elif defined(SHADING_TOON)
    // Three colours, no ambient, emission or specular; the outline is painted after the resolve.
    vec2 t = toonTerms(vPosition, N);
    color = finish(t.y > uToonHighlightThreshold ? uToonHighlight : t.x > uToonThreshold ? uKd * vColor : uToonShadow * vColor, vec3(0.0));
#elif defined(SHADING_NORMALS)
    color = 0.5 + 0.5 * normalize(uViewRotation * N);
#ifdef NORMALS_LINEARISED
    color = srgbDecode(color);
#endif
#else // SHADING_UNLIT
    color = finish(uKd * vColor, vec3(0.0));
#endif
    color = clamp(color, 0.0, 1.0);
#ifdef SRGB_OUTPUT
    // Each sample encoded for the 8-bit frame (GL's conversion is then ⌊255·c + ½⌋); an MSAA
    // resolve (resolve.frag) decodes them to average. The normals mode's value is never encoded:
    // colorFeatures leaves SRGB_OUTPUT out there.
    color = srgbEncode(color);
#endif
#ifdef ALPHA_MASK
    // Discarded per sample (MSAA draws mask objects with sample shading): no colour, depth or ids.
    if (fragmentAlpha() < uAlphaCutoff) discard;
#endif
#ifdef ALPHA_BLEND
    // Premultiplied, in linear values (colorFeatures leaves SRGB_OUTPUT out of composited frames):
    // the blend pass's GL_ONE, GL_ONE_MINUS_SRC_ALPHA is then the format's P ← a·C + (1 − a)·P.
    float a = fragmentAlpha();
    fragColor = vec4(a * color, a);
#else
    fragColor = vec4(color, 1.0);
#endif
#ifdef EXTRA_BUFFERS
    outViewDepth = vViewDepth;
    outObject = uObject;
#ifdef WRITE_NORMAL
    vec3 B = normalize(vBufferNormal);
    if (!gl_FrontFacing) B = -B;
    outNormal = vec4(0.5 + 0.5 * B, 0.0);
#endif
#endif
}
