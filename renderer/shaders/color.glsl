// The IEC 61966-2-1 curve of sRGB output (SCENE-FORMAT.md, Output), in the shaders that need it:
// scene.frag encodes each sample; resolve.frag decodes them (a table of the levels' linear values,
// computed in double) to average in linear, then encodes.
#if defined(NORMALS_LINEARISED) || (defined(SRGB_OUTPUT) && defined(COLOR_16))
// The curve's inverse, exact to 16 bits: the 16-bit resolve's decode, and a normals-mode value in
// a composited sRGB frame, decoded so that the composite pass's encode writes it as it is (the
// normals mode is never encoded).
vec3 srgbDecode(vec3 e) {
    return mix(e / 12.92, pow((e + 0.055) / 1.055, vec3(2.4)), greaterThan(e, vec3(0.04045)));
}
#endif
#ifdef SRGB_OUTPUT
#ifdef COLOR_16
// 16-bit output (format 1.2's bit_depth 16) conforms within 8 levels of 65535: the polynomial
// below is off by up to 1.2·10⁻⁴ (8 levels) in float, so the curve itself, pow and all (within
// 10⁻⁶); the resolve decodes by srgbDecode above, not by a table of 65,536 levels.
vec3 srgbEncode(vec3 c) {
    return mix(12.92 * c, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, greaterThan(c, vec3(0.0031308)));
}
#else
// Above the linear segment, the curve 1.055·c^(1/2.4) − 0.055 as a degree-5 polynomial in t = c^(1/8)
// (three square roots), fitted minimax over [0.0031308, 1]: within 3·10⁻⁵ of a level in exact
// arithmetic and 1.2·10⁻⁴ in float, so ⌊255·e + ½⌋ is the IEC curve's level for all but 1,569 of
// the 70 million floats there (each within 10⁻⁴ of a level's boundary); about a quarter of what
// pow's log2 and exp2 cost llvmpipe per fragment (bench/output-kinds).
vec3 srgbEncode(vec3 c) {
    vec3 t = sqrt(sqrt(sqrt(c)));
    vec3 e = ((((-0.0341031738 * t + 0.313188314) * t + 0.909054577) * t - 0.162825122) * t + 0.0329001956) * t - 0.0582148768;
    return mix(12.92 * c, e, greaterThan(c, vec3(0.0031308)));
}
#endif
#endif
