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
// The fast path (renderer/ShadowCells.h): per light its grid's first header and size (0: walk the
// BVH), a directional light's scaled axes, and the receiver's object and plane (0 where not flat).
uniform isamplerBuffer uShadowHeaders;
uniform isamplerBuffer uShadowEntries;
uniform ivec2 uShadowGrid[NUM_LIGHTS];
uniform vec4 uShadowU[NUM_LIGHTS];
uniform vec4 uShadowV[NUM_LIGHTS];
uniform int uShadowObject;
uniform vec4 uShadowPlane;
uniform mat4 uShadowFromObject; // object → normalised world
// Per light: its normalised position (w = 1), or 3·(−direction) (w = 0: the ray leaves the box of
// diagonal 1 before its end).
uniform vec4 uShadowLight[NUM_LIGHTS];

// The shaded point in normalised coordinates: set before lightAt or toonTerms.
vec3 shadowPoint;

// Whether the open segment from `from` to from + d meets triangle t: Möller–Trumbore with u, v and
// the segment parameter times det, compared with det's sign, no division.
bool triangleBlocks(int t, vec3 from, vec3 d) {
    vec3 v0 = texelFetch(uShadowTriangles, 3 * t).xyz, e1 = texelFetch(uShadowTriangles, 3 * t + 1).xyz, e2 = texelFetch(uShadowTriangles, 3 * t + 2).xyz;
    vec3 p = cross(d, e2);
    float det = dot(e1, p);
    vec3 s = from - v0;
    vec3 q = cross(s, e1);
    vec3 uvt = vec3(dot(s, p), dot(d, q), dot(e2, q)) * (det > 0.0 ? 1.0 : -1.0);
    float a = abs(det);
    return a > 0.0 && uvt.x >= 0.0 && uvt.y >= 0.0 && uvt.x + uvt.y <= a && uvt.z > 0.0 && uvt.z < a;
}

#ifdef SHADOW_WALK
// One loop, a node or a triangle an iteration (a leaf's triangles are queued, its escape taken):
// no inner loop for SIMD lanes to wait in.
bool segmentBlocked(vec3 from, vec3 d) {
    vec3 inv = 1.0 / mix(vec3(1e-30), d, greaterThan(abs(d), vec3(1e-30)));
    int i = 0, t = 0, last = 0;
    while (t < last || i < uShadowNodeCount) {
        if (t < last) {
            if (triangleBlocks(t++, from, d)) return true;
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

#endif

// The light's cell of `from` (the segment's projection from the light, or along it), its
// triangles nearest first until one is not nearer than `from`. A flat receiver with the segment on
// one side of its plane cannot block it: its own entries are skipped, and a cell of them alone is lit.
bool cellsBlocked(int i, vec3 from, vec3 d, bool directional) {
    ivec2 grid = uShadowGrid[i];
    int cell;
    float key;
    if (directional) {
        key = dot(from, d * (-1.0 / 3.0));
        int cu = clamp(int(floor(dot(from, uShadowU[i].xyz) + uShadowU[i].w)), 0, grid.y - 1);
        int cv = clamp(int(floor(dot(from, uShadowV[i].xyz) + uShadowV[i].w)), 0, grid.y - 1);
        cell = cv * grid.y + cu;
    } else {
        key = length(d);
        vec3 r = -d, m = abs(r);
        int axis = m.x >= m.y && m.x >= m.z ? 0 : (m.y >= m.z ? 1 : 2);
        float major = axis == 0 ? m.x : (axis == 1 ? m.y : m.z);
        float along = axis == 0 ? r.x : (axis == 1 ? r.y : r.z);
        float cb = axis == 0 ? r.y : r.x, cc = axis == 2 ? r.y : r.z;
        int face = 2 * axis + (along < 0.0 ? 1 : 0);
        int ci = clamp(int(floor((cb / major + 1.0) * 0.5 * float(grid.y))), 0, grid.y - 1);
        int cj = clamp(int(floor((cc / major + 1.0) * 0.5 * float(grid.y))), 0, grid.y - 1);
        cell = (face * grid.y + cj) * grid.y + ci;
    }
    ivec4 h = texelFetch(uShadowHeaders, grid.x + cell);
    float side = dot(uShadowPlane.xyz, from) + uShadowPlane.w, sideEnd = dot(uShadowPlane.xyz, from + d) + uShadowPlane.w;
    bool flatSide = abs(side) > 1e-7 && side * sideEnd > 0.0;
    if (h.y == 0 || (flatSide && h.z == uShadowObject)) return false;
    for (int e = h.x; e < h.x + h.y; ++e) {
        ivec4 entry = texelFetch(uShadowEntries, e);
        if (intBitsToFloat(entry.y) >= key) break;
        if (flatSide && entry.z == uShadowObject) continue;
        if (triangleBlocks(entry.x, from, d)) return true;
    }
    return false;
}

// Whether light i is blocked at shadowPoint with the unit shading normal N (two-sided already).
bool shadowed(int i, vec3 N) {
    if (((SHADOW_LIGHTS >> uint(i)) & 1u) == 0u) return false;
    vec3 from = shadowPoint + 1e-4 * N;
    vec4 light = uShadowLight[i];
    vec3 d = light.w == 0.0 ? light.xyz : light.xyz - from;
#ifdef SHADOW_WALK
    if (uShadowGrid[i].y == 0) return segmentBlocked(from, d);
#endif
    return cellsBlocked(i, from, d, light.w == 0.0);
}
#endif
