// One fragment of an object: picks the side it faces, finishes the shading mode, clamps.

in vec3 vPosition;
in vec3 vNormal;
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

#ifdef SRGB_OUTPUT
// The normals mode shows 0.5 + 0.5·N whatever the colour space: undo the encode applied later.
vec3 srgbDecode(vec3 c) {
    return mix(c / 12.92, pow((c + 0.055) / 1.055, vec3(2.4)), step(vec3(0.04045), c));
}
#endif

void main() {
    vec3 color;
#if defined(SHADING_PHONG) || defined(SHADING_NORMALS) || defined(SHADING_TOON)
    vec3 N = normalize(vNormal);
    if (!gl_FrontFacing) N = -N;
#endif
#if defined(SHADING_PHONG)
    LightSums s = lightAt(vPosition, N);
    color = baseColor(s, vColor) + specularColor(s);
#elif defined(SHADING_GOURAUD)
    color = gl_FrontFacing ? vBaseFront + vSpecularFront : vBaseBack + vSpecularBack;
#elif defined(SHADING_FLAT)
    LightSums s;
    s.ambient = gl_FrontFacing ? vFlatAmbient : vFlatAmbientBack;
    s.diffuse = gl_FrontFacing ? vFlatDiffuse : vFlatDiffuseBack;
    color = baseColor(s, vColor) + (gl_FrontFacing ? vFlatSpecular : vFlatSpecularBack);
#elif defined(SHADING_TOON)
    // Three colours, no ambient, emission or specular; the outline is painted after the resolve.
    vec2 t = toonTerms(vPosition, N);
    color = t.y > uToonHighlightThreshold ? uToonHighlight : t.x > uToonThreshold ? uKd * vColor : uToonShadow * vColor;
#elif defined(SHADING_NORMALS)
    color = 0.5 + 0.5 * normalize(uViewRotation * N);
#ifdef SRGB_OUTPUT
    color = srgbDecode(color);
#endif
#else // SHADING_UNLIT
    color = uKd * vColor;
#endif
    fragColor = vec4(clamp(color, 0.0, 1.0), 1.0);
}
