// The format's lighting (SCENE-FORMAT.md, "Shading, normative"), shared by both stages.
// Positions are eye-relative world coordinates; N is unit and already two-sided.

// The sums with the material's colours in them: each product of a material colour and a light's
// is one uniform, computed once per draw in double (ScenePass), so a fragment adds terms only.
struct LightSums {
    vec3 ambient;  // Ka·(Σ ambient-light colours + Σ att·spot·light.ambient)
    vec3 diffuse;  // Σ att·spot·max(N·L, 0)·Kd·C
    vec3 specular; // Σ att·spot·max(R·V, 0)^shininess·Ks·C, only where N·L > 0
};

uniform vec3 uKaAmbient; // Ka·Σ ambient-light colours
uniform float uShininess;
uniform vec3 uViewDirection; // orthographic: V = −uViewDirection

#if NUM_LIGHTS > 0
uniform vec4 uLightPosition[NUM_LIGHTS];    // xyz; w = 0: directional
uniform vec3 uLightDirection[NUM_LIGHTS];   // the way the light travels
uniform vec3 uLightDiffuse[NUM_LIGHTS];  // Kd·C
uniform vec3 uLightSpecular[NUM_LIGHTS]; // Ks·C
uniform vec3 uLightAmbient[NUM_LIGHTS];  // Ka·light.ambient
uniform vec3 uLightAttenuation[NUM_LIGHTS]; // constant, linear, quadratic
uniform vec2 uLightSpot[NUM_LIGHTS];        // cos(cutoff) (−2: not a spot), exponent
#endif

// x^e with 0⁰ = 1, as the format says.
float powZero(float x, float e) {
    return e == 0.0 ? 1.0 : pow(max(x, 0.0), e);
}

// |v| without overflow or underflow: length() squares, so in float it fails beyond about 1e19 and
// below about 1e-19 (a scene drawn at 1e20 or 1e-20 units must shade as at 1). Scaled by the
// largest component first.
float safeLength(vec3 v) {
    float m = max(max(abs(v.x), abs(v.y)), abs(v.z));
    return m > 0.0 ? m * length(v / m) : 0.0;
}

// v/|v|, `fallback` where v = 0. With SAFE_DIRECTIONS (a frame at extreme magnitudes), without
// overflow or underflow, by the same scaling; otherwise v·v stays within float's range
// (FramePlan::plainDirections) except within ~1e-19 of a light, which is then "on the surface".
vec3 safeNormalize(vec3 v, vec3 fallback) {
#ifdef SAFE_DIRECTIONS
    float m = max(max(abs(v.x), abs(v.y)), abs(v.z));
    vec3 w = v * (1.0 / m);
    return m > 0.0 ? w * inversesqrt(dot(w, w)) : fallback;
#else
    float q = dot(v, v);
    return q > 0.0 ? v * inversesqrt(q) : fallback;
#endif
}

vec3 viewVector(vec3 P) {
#ifdef ORTHOGRAPHIC
    return -uViewDirection;
#else
    return safeNormalize(-P, vec3(0.0, 0.0, 1.0));
#endif
}

#if NUM_LIGHTS > 0
// Light i at P: the unit vector L toward it, and att·spot.
float lightTerm(int i, vec3 P, vec3 N, out vec3 L) {
    float weight = 1.0;
#if !defined(ALL_POSITIONAL)
    if (uLightPosition[i].w == 0.0) {
        L = -uLightDirection[i];
        return 1.0;
    }
#endif
#if !defined(ALL_DIRECTIONAL)
    vec3 toLight = uLightPosition[i].xyz - P;
    // A light exactly on the surface has no direction: treat it as straight above.
    L = safeNormalize(toLight, N);
#ifdef HAS_ATTENUATION
    float d = safeLength(toLight);
    vec3 k = uLightAttenuation[i];
    weight = 1.0 / (k.x + d * (k.y + k.z * d)); // no 0·∞ when kq = 0 and d² would overflow
#endif
#ifdef HAS_SPOT_LIGHTS
    if (uLightSpot[i].x > -1.5) {
        float c = dot(-L, uLightDirection[i]);
        weight *= c >= uLightSpot[i].x ? powZero(c, uLightSpot[i].y) : 0.0;
    }
#endif
#endif
    return weight;
}

// max(R·V, 0) (or N·H for Blinn), given N·L > 0.
float specularBase(vec3 N, vec3 L, vec3 V, float nDotL) {
#ifdef SPECULAR_BLINN
    vec3 H = L + V;
    float hl = length(H);
    return hl > 0.0 ? max(dot(N, H / hl), 0.0) : 0.0;
#else
    vec3 R = 2.0 * nDotL * N - L;
    return max(dot(R, V), 0.0);
#endif
}
#endif

LightSums lightAt(vec3 P, vec3 N) {
    LightSums s;
    s.ambient = uKaAmbient;
    s.diffuse = vec3(0.0);
    s.specular = vec3(0.0);
#if NUM_LIGHTS > 0
#ifdef HAS_SPECULAR
    vec3 V = viewVector(P);
#endif
    for (int i = 0; i < NUM_LIGHTS; ++i) {
        vec3 L;
        float weight = lightTerm(i, P, N, L);
#ifdef HAS_LIGHT_AMBIENT
        s.ambient += weight * uLightAmbient[i];
#endif
        float nDotL = dot(N, L);
#ifdef HAS_SHADOWS
        if (nDotL > 0.0 && weight > 0.0 && shadowed(i, N)) continue; // its ambient term stays
#endif
        if (nDotL > 0.0) {
            s.diffuse += (weight * nDotL) * uLightDiffuse[i];
#ifdef HAS_SPECULAR
            s.specular += (weight * powZero(specularBase(N, L, V, nDotL), uShininess)) * uLightSpecular[i];
#endif
        }
    }
#endif
    return s;
}

// Toon: dt = max att·spot·max(N·L, 0), st = max att·spot·(R·V)^shininess where N·L > 0.
vec2 toonTerms(vec3 P, vec3 N) {
    vec2 t = vec2(0.0);
#if NUM_LIGHTS > 0
    vec3 V = viewVector(P);
    for (int i = 0; i < NUM_LIGHTS; ++i) {
        vec3 L;
        float weight = lightTerm(i, P, N, L);
        float nDotL = dot(N, L);
#ifdef HAS_SHADOWS
        if (nDotL > 0.0 && weight > 0.0 && shadowed(i, N)) continue;
#endif
        if (nDotL > 0.0) {
            t.x = max(t.x, weight * nDotL);
            t.y = max(t.y, weight * powZero(specularBase(N, L, V, nDotL), uShininess));
        }
    }
#endif
    return t;
}

uniform vec3 uKd; // unlit and toon
uniform vec3 uEmission;

vec3 baseColor(LightSums s, vec3 vertexColor) {
    return uEmission + vertexColor * (s.ambient + s.diffuse);
}

vec3 specularColor(LightSums s) {
#ifdef HAS_SPECULAR
    return s.specular;
#else
    return vec3(0.0);
#endif
}
