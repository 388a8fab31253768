// The outline rule on synthetic buffers: ring width, no gaps, occlusion edges, nothing inside.
#include "renderer/Outline.h"

#include <gtest/gtest.h>

using namespace trompe;

namespace {
struct Buffers {
    int w, h;
    std::vector<float> depth;
    std::vector<int32_t> object;
    Buffers(int w, int h) : w(w), h(h), depth(size_t(w) * h, 0), object(size_t(w) * h, 0) {}
    void disk(double cx, double cy, double r, int id, float z) {
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
                if ((x + 0.5 - cx) * (x + 0.5 - cx) + (y + 0.5 - cy) * (y + 0.5 - cy) < r * r) object[size_t(y) * w + x] = id, depth[size_t(y) * w + x] = z;
    }
};

// Chebyshev distance from (x, y) to the nearest pixel that is not `id`.
int distanceToOther(const Buffers& b, int x, int y, int id) {
    for (int d = 1;; ++d)
        for (int dy = -d; dy <= d; ++dy)
            for (int dx = -d; dx <= d; ++dx) {
                int qx = x + dx, qy = y + dy;
                if (qx < 0 || qy < 0 || qx >= b.w || qy >= b.h) continue;
                if (b.object[size_t(qy) * b.w + qx] != id) return d;
            }
}
} // namespace

TEST(OutlineTest, ADiskGetsARingOfExactlyTheWidth) {
    for (int width : {1, 2, 5}) {
        Buffers b(64, 64);
        b.disk(32, 32, 20, 1, 5.0f);
        auto painted = toonOutline(b.w, b.h, b.depth, b.object, {0, width});
        for (int y = 0; y < 64; ++y)
            for (int x = 0; x < 64; ++x) {
                if (b.object[size_t(y) * 64 + x] != 1) {
                    EXPECT_EQ(painted[size_t(y) * 64 + x], 0);
                    continue;
                }
                // Painted exactly where the background is within Chebyshev distance ≤ width.
                EXPECT_EQ(painted[size_t(y) * 64 + x] == 1, distanceToOther(b, x, y, 1) <= width) << x << "," << y << " width " << width;
            }
    }
}

TEST(OutlineTest, OcclusionEdgesGoOnTheNearerSurfaceOnly) {
    Buffers b(64, 64);
    b.disk(32, 32, 25, 1, 10.0f); // far, toon
    b.disk(32, 32, 10, 2, 5.0f);  // near, toon, in front
    auto painted = toonOutline(b.w, b.h, b.depth, b.object, {0, 2, 2});
    // The near disk's contour against the far one is an edge (z_q = 10 > 1.1·5); the far disk
    // gets no line around the occluder (z_q = 5 is nearer).
    EXPECT_EQ(painted[size_t(32) * 64 + 32 - 9], 2);
    EXPECT_EQ(painted[size_t(32) * 64 + 32 - 11], 0);
    EXPECT_EQ(painted[size_t(32) * 64 + 32 - 24], 1);
}

TEST(OutlineTest, SmoothDepthChangesDrawNoLine) {
    Buffers b(32, 32);
    for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 32; ++x) b.object[size_t(y) * 32 + x] = 1, b.depth[size_t(y) * 32 + x] = 5.0f + 0.05f * x; // a tilted plane
    auto painted = toonOutline(32, 32, b.depth, b.object, {0, 3});
    for (int32_t p : painted) EXPECT_EQ(p, 0) << "pixels outside the image are ignored, and a 1% slope is no edge";
}

TEST(OutlineTest, NonToonObjectsAndWidthZeroGetNothing) {
    Buffers b(32, 32);
    b.disk(16, 16, 8, 1, 5.0f);
    for (int32_t p : toonOutline(32, 32, b.depth, b.object, {0, 0})) EXPECT_EQ(p, 0);
}
