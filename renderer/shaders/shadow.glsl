// Format 1.2's exact shadows (SCENE-FORMAT.md, "Shadows, normative"): a light with shadows is
// blocked at P when the open segment from P + δN to it meets a casting triangle. One ray per
// shaded point and light, through the BVH of renderer/ShadowBvh.h (its layout is written there),
// in coordinates normalised to the visible objects' box: δ is 10⁻⁴ there.
#ifdef HAS_SHADOWS
// Buffer textures, not storage buffers: llvmpipe (Mesa 22.3) made a frame of SSBO reads cost
// seconds in proportion to the buffers' size (docs/shadows.md). Nodes as ints (two texels each:
// lo.xyz and escape, hi.xyz and leaf; the floats by their bits), triangles as floats (three each).
uniform isamplerBuffer uShadowNodes;
uniform samplerBuffer uShadowTriangles;
uniform int uShadowNodeCount;
uniform mat4 uShadowFromObject; // object → normalised world
// Per light: its normalised position (w = 1), or 3·(−direction) (w = 0: the ray leaves the box of
// diagonal 1 before its end).
uniform vec4 uShadowLight[NUM_LIGHTS];

// The shaded point in normalised coordinates: set before lightAt or toonTerms.
vec3 shadowPoint;

// One loop, a node or a triangle an iteration (a leaf's triangles are queued, its escape taken):
// no inner loop for SIMD lanes to wait in.
bool segmentBlocked(vec3 from, vec3 d) {
    vec3 inv = 1.0 / mix(vec3(1e-30), d, greaterThan(abs(d), vec3(1e-30)));
    int i = 0, t = 0, last = 0;
    while (t < last || i < uShadowNodeCount) {
        if (t < last) {
            vec3 v0 = texelFetch(uShadowTriangles, 3 * t).xyz, e1 = texelFetch(uShadowTriangles, 3 * t + 1).xyz, e2 = texelFetch(uShadowTriangles, 3 * t + 2).xyz;
            ++t;
            vec3 p = cross(d, e2);
            float det = dot(e1, p);
            vec3 s = from - v0;
            vec3 q = cross(s, e1);
            // u, v and the segment parameter, times det: compared with det's sign, no division.
            vec3 uvt = vec3(dot(s, p), dot(d, q), dot(e2, q)) * sign(det);
            float a = abs(det);
            if (a > 0.0 && uvt.x >= 0.0 && uvt.y >= 0.0 && uvt.x + uvt.y <= a && uvt.z > 0.0 && uvt.z < a) return true;
            continue;
        }
        ivec4 lo = texelFetch(uShadowNodes, 2 * i), hi = texelFetch(uShadowNodes, 2 * i + 1);
        vec3 t0 = (intBitsToFloat(lo.xyz) - from) * inv, t1 = (intBitsToFloat(hi.xyz) - from) * inv;
        vec3 tn = min(t0, t1), tf = max(t0, t1);
        bool hit = max(max(tn.x, tn.y), max(tn.z, 0.0)) <= min(min(tf.x, tf.y), min(tf.z, 1.0));
        if (hit && hi.w >= 0) {
            t = hi.w >> 3;
            last = t + (hi.w & 7);
        }
        i = hit && hi.w < 0 ? i + 1 : lo.w;
    }
    return false;
}

// Whether light i is blocked at shadowPoint with the unit shading normal N (two-sided already).
bool shadowed(int i, vec3 N) {
    if (((SHADOW_LIGHTS >> uint(i)) & 1u) == 0u) return false;
    vec3 from = shadowPoint + 1e-4 * N;
    vec4 light = uShadowLight[i];
    return segmentBlocked(from, light.w == 0.0 ? light.xyz : light.xyz - from);
}
#endif
