#include "Output.h"

#include <algorithm>
#include <cmath>

namespace trompe::reference {

// The toon outline by the letter of SCENE-FORMAT.md, on the per-pixel object and view depth:
// for each toon pixel p, look for an edge pixel e of its object with Chebyshev distance < width.
// Where an edge decision is uncertain (a pixel of the 3×3 whose coverage changes within the jitter,
// or a depth ratio within 10⁻⁵ of 1.1), every pixel of the object that the decision could paint
// is a tie: the outline follows coverage, which the Conformance rule leaves to either side.
// Format 1.2's instances: "that toon object" is objects[k], all its instances together (r.object is
// k on every one of them), so an edge pixel of one instance paints the pixels of another instance of
// the same object within the width, and never those of another object.
void paintOutlines(const Scene& scene, const ResolvedScene& resolved, Result& r, const std::vector<bool>& uncertainCover) {
    const int W = r.image.width, H = r.image.height;
    auto widthOf = [&](int object) {
        if (object < 0) return 0;
        const ResolvedObject& o = resolved.objects[size_t(object)];
        return o.shading == ShadingMode::Toon ? o.material->toon.outlineWidth : 0;
    };
    std::vector<char> uncertain(size_t(W) * H, 0);
    auto isEdge = [&](int x, int y) {
        size_t p = size_t(y) * W + x;
        bool edge = false;
        if (uncertainCover[p]) uncertain[p] = 1;
        for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
                int qx = x + dx, qy = y + dy;
                if ((dx || dy) && qx >= 0 && qy >= 0 && qx < W && qy < H) {
                    size_t q = size_t(qy) * W + qx;
                    if (uncertainCover[q] || (r.object[q] >= 0 && std::fabs(r.viewDepth[q] - 1.1 * r.viewDepth[p]) <= 1e-5 * std::fabs(1.1 * r.viewDepth[p])))
                        uncertain[p] = 1;
                    if (r.object[q] < 0 || r.viewDepth[q] > 1.1 * r.viewDepth[p]) edge = true;
                }
            }
        return edge;
    };
    std::vector<char> edge(size_t(W) * H, 0);
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) edge[size_t(y) * W + x] = widthOf(r.object[size_t(y) * W + x]) > 0 && isEdge(x, y);
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            int w = widthOf(r.object[size_t(y) * W + x]);
            for (int ey = std::max(0, y - w + 1); ey <= std::min(H - 1, y + w - 1) && w > 0; ++ey)
                for (int ex = std::max(0, x - w + 1); ex <= std::min(W - 1, x + w - 1); ++ex)
                    if (uncertain[size_t(ey) * W + ex]) r.tie[size_t(y) * W + x] = true;
        }
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            size_t p = size_t(y) * W + x;
            int object = r.object[p], w = widthOf(object);
            bool painted = false;
            for (int ey = std::max(0, y - w + 1); ey <= std::min(H - 1, y + w - 1) && !painted && w > 0; ++ey)
                for (int ex = std::max(0, x - w + 1); ex <= std::min(W - 1, x + w - 1) && !painted; ++ex) {
                    size_t e = size_t(ey) * W + ex;
                    painted = edge[e] && r.object[e] == object;
                }
            if (!painted) continue;
            r.outline[p] = true;
            const Vec3& c = scene.materialOf(scene.objects[size_t(object)]).toon.outline;
            for (int k = 0; k < 3; ++k) r.linear[4 * p + k] = c[k];
            // The outline colour, opaque, encoded and quantised as any colour (protocol/README.md).
            uint16_t q[4];
            quantise(scene, glm::dvec4(c[0], c[1], c[2], 1.0), false, q);
            storePixel(r.image, p, q);
            std::copy_n(q, r.image.channels, r.low.data() + p * r.image.channels);
            std::copy_n(q, r.image.channels, r.high.data() + p * r.image.channels);
        }
}

} // namespace trompe::reference
