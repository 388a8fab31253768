// The format's mapping functions on the GPU (renderer/UvMapping.cpp is the CPU twin), evaluated per
// fragment from the interpolated object-space point p (relative to the mapping centre).
#ifdef MAPPING_FRAGMENT

uniform vec3 uMappingSize; // the mesh's object-space bounding-box sizes

float ratioOf(float x, float size) { return size > 0.0 ? x / size + 0.5 : 0.5; }

// The plane basis (b, c) of axis a, b × c = a: y → (x, −z), z → (x, y), x → (−z, y).
vec2 planarUv(vec3 p, int axis) {
    if (axis == 1) return vec2(ratioOf(p.x, uMappingSize.x), ratioOf(-p.z, uMappingSize.z));
    if (axis == 2) return vec2(ratioOf(p.x, uMappingSize.x), ratioOf(p.y, uMappingSize.y));
    return vec2(ratioOf(-p.z, uMappingSize.z), ratioOf(p.y, uMappingSize.y));
}

float aroundAxis(vec3 p, int axis) {
    // (b′, c′) = (x, z) for y, (y, x) for z, (z, y) for x
    vec2 bc = axis == 1 ? p.xz : axis == 2 ? p.yx : p.zy;
    return 0.5 + atan(bc.x, bc.y) / 6.283185307179586;
}

vec2 boxUv(vec3 p, vec3 n) {
    vec3 a = abs(n);
    int dominant = a.x >= a.y && a.x >= a.z ? 0 : a.y >= a.z ? 1 : 2; // ties: x, then y, then z
    vec2 uv = planarUv(p, dominant);
    float s = dominant == 0 ? n.x : dominant == 1 ? n.y : n.z;
    if (s < 0.0 && dominant != 1) uv.x = 1.0 - uv.x;
    if (s < 0.0 && dominant == 1) uv.y = 1.0 - uv.y;
    return uv;
}

vec2 mapUv(vec3 p, vec3 faceNormal) {
#if defined(MAPPING_PLANAR)
    return planarUv(p, MAPPING_AXIS);
#elif defined(MAPPING_BOX)
    return boxUv(p, faceNormal);
#elif defined(MAPPING_CYLINDRICAL)
    float along = MAPPING_AXIS == 0 ? faceNormal.x : MAPPING_AXIS == 1 ? faceNormal.y : faceNormal.z;
    // A cap: |n̂·a| > cos 45°. Exactly 45° (a house's roof) is not one; float rounding must not
    // tip it, so the test leaves it a margin of 10⁻⁶.
    if (along * along > (0.5 + 1e-6) * dot(faceNormal, faceNormal)) return boxUv(p, faceNormal);
    float h = MAPPING_AXIS == 0 ? p.x : MAPPING_AXIS == 1 ? p.y : p.z;
    float size = MAPPING_AXIS == 0 ? uMappingSize.x : MAPPING_AXIS == 1 ? uMappingSize.y : uMappingSize.z;
    return vec2(aroundAxis(p, MAPPING_AXIS), ratioOf(h, size));
#else // MAPPING_SPHERICAL
    float r = length(p);
    if (r == 0.0) return vec2(0.5);
    float s = clamp((MAPPING_AXIS == 0 ? p.x : MAPPING_AXIS == 1 ? p.y : p.z) / r, -1.0, 1.0);
    float u = abs(s) == 1.0 ? 0.5 : aroundAxis(p, MAPPING_AXIS);
    // Not asin(s): llvmpipe's is off by up to 1.4·10⁻⁴ in v (9 levels of 65535; a nearest texel's
    // edge moved 14 times the 10⁻⁵ the Conformance rule allows, differential seed 64); atan of the
    // axis coordinate over the distance from the axis is the same angle, to a level of 65535.
    float h = MAPPING_AXIS == 0 ? p.x : MAPPING_AXIS == 1 ? p.y : p.z;
    return vec2(u, atan(h, length(p - h * vec3(MAPPING_AXIS == 0, MAPPING_AXIS == 1, MAPPING_AXIS == 2))) / 3.141592653589793 + 0.5);
#endif
}
#endif
