// Format 1.2's composited frames (blend objects; SCENE-FORMAT.md, Transparency): every sample holds
// a premultiplied linear value (P, A), the background's (rgb·a, a) where nothing opaque covers it,
// an opaque surface's (C, 1), the blend layers composited over either. The Output rule then: the
// samples' premultiplied mean, unpremultiplied (where the mean alpha is 0: the background's RGB),
// encoded, for GL's ⌊255·c + ½⌋ (⌊65535·c + ½⌋).

#ifdef MULTISAMPLE_INPUT
uniform sampler2DMS uSamples;
#else
uniform sampler2D uSamples;
#endif
uniform vec4 uBackground; // linear, clamped to [0, 1]

layout(location = 0) out vec4 fragColor;

void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    vec4 mean = vec4(0.0);
#ifdef MULTISAMPLE_INPUT
    for (int s = 0; s < SAMPLES; ++s) mean += texelFetch(uSamples, p, s);
    mean /= float(SAMPLES);
#else
    mean = texelFetch(uSamples, p, 0);
#endif
    vec3 c = mean.a > 0.0 ? clamp(mean.rgb / mean.a, 0.0, 1.0) : uBackground.rgb;
#ifdef SRGB_OUTPUT
    c = srgbEncode(c);
#endif
    fragColor = vec4(c, clamp(mean.a, 0.0, 1.0));
}
