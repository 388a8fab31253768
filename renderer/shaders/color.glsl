// The IEC 61966-2-1 curve of sRGB output (SCENE-FORMAT.md, Output), in the shaders that need it:
// scene.frag encodes each sample, resolve.frag decodes them to average in linear, then encodes.
#ifdef SRGB_OUTPUT
vec3 srgbEncode(vec3 c) {
    return mix(12.92 * c, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, greaterThan(c, vec3(0.0031308)));
}

vec3 srgbDecode(vec3 e) {
    return mix(e / 12.92, pow((e + 0.055) / 1.055, vec3(2.4)), greaterThan(e, vec3(0.04045)));
}
#endif
