// The Output rule's MSAA resolve (SCENE-FORMAT.md) where a blit cannot do it: a background that is
// not opaque (unpremultiply) or sRGB output (the mean is of linear values, the encode after it).
// The samples are 8-bit (16 with COLOR_16), cleared to 0: alpha 1 where an (opaque) object covers the sample, its
// colour clamped and, with SRGB_OUTPUT, already encoded by scene.frag; alpha 0 where nothing does,
// and such a sample is the background's exact value here. Writes the pixel's encoded colour and
// its mean alpha, straight (not premultiplied), for GL's ⌊255·c + ½⌋ (⌊65535·c + ½⌋). With sRGB, in two passes:
// RESOLVE_MARK writes the pixels whose samples are equal and marks the others in the depth buffer,
// RESOLVE_EDGES resolves the marked ones.

uniform sampler2DMS uSamples;
uniform vec4 uBackground;    // linear, clamped to [0, 1]
uniform vec4 uBackgroundOut; // its levels in the output's colour space (encoded in double) as k/255
#if defined(SRGB_OUTPUT) && !defined(COLOR_16)
uniform float uDecode[256]; // the linear value of each 8-bit sRGB level, computed in double
#endif

layout(location = 0) out vec4 fragColor;

void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    vec4 v[SAMPLES];
    bool same = true;
    for (int s = 0; s < SAMPLES; ++s) {
        v[s] = texelFetch(uSamples, p, s);
        same = same && v[s] == v[0];
    }
#ifndef RESOLVE_EDGES
    // Inside an object or the background (most pixels): its value as it is, nothing to average.
    if (same) {
        fragColor = v[0].a > 0.5 ? vec4(v[0].rgb, 1.0) : uBackgroundOut;
#ifdef RESOLVE_MARK
        gl_FragDepth = 0.0;
#endif
        return;
    }
#ifdef RESOLVE_MARK
    // An edge, marked for the pass behind the depth test (RESOLVE_EDGES), which resolves the edges
    // alone: llvmpipe skips the blocks the test rejects whole, where the sRGB decode below would
    // otherwise run for every pixel (SIMD lanes run both sides of a branch).
    fragColor = vec4(0.0);
    gl_FragDepth = 1.0;
    return;
#endif
#endif
    vec3 covered = vec3(0.0); // the sum of the covered samples' linear colours
    float n = 0.0;            // how many are covered
    for (int s = 0; s < SAMPLES; ++s) {
        if (v[s].a > 0.5) {
#if defined(SRGB_OUTPUT) && defined(COLOR_16)
            covered += srgbDecode(v[s].rgb);
#elif defined(SRGB_OUTPUT)
            ivec3 level = ivec3(v[s].rgb * 255.0 + 0.5);
            covered += vec3(uDecode[level.r], uDecode[level.g], uDecode[level.b]);
#else
            covered += v[s].rgb;
#endif
            n += 1.0;
        }
    }
    // The premultiplied mean, unpremultiplied: the uncovered samples weigh the background's alpha.
    float background = (float(SAMPLES) - n) * uBackground.a;
    float weight = n + background;
    vec3 c = weight > 0.0 ? (covered + background * uBackground.rgb) / weight : uBackground.rgb;
#ifdef SRGB_OUTPUT
    c = srgbEncode(c);
#endif
    fragColor = vec4(c, weight / float(SAMPLES));
}
