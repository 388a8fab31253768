// GlRenderer's caches across renders (meshes, GPU meshes, textures): a repeat is served from them
// with the same bytes, a changed input never is, and the budget holds.
#include "support/GLFixture.h"
#include "support/SceneSupport.h"

#include <gtest/gtest.h>

using namespace trompe;
using trompe::testing::sceneFrom;

namespace {

std::string scene(const std::string& mesh, const std::string& texture, const std::string& wrap = "repeat") {
    return R"({"version": 1, "output": {"width": 64, "height": 48},
        "textures": {"t": {"source": )" +
           texture + R"(, "filter": "nearest", "wrap": ")" + wrap + R"("}},
        "materials": {"m": {"diffuse": [0.9, 0.8, 0.7], "texture": "t"}},
        "meshes": {"a": )" +
           mesh + R"(, "b": {"primitive": "torus", "slices": 24, "stacks": 12}},
        "objects": [{"mesh": "a", "material": "m", "uv_mapping": {"type": "planar", "scale": [3, 3]}},
                    {"mesh": "b", "transform": {"translate": [1.5, 0, -1]}}]})";
}

const std::string triangle = R"({"positions": [-1,-1,0, 1,-1,0, 0,1,0]})";
const std::string texels = R"({"texels": {"width": 2, "height": 2, "rgba8": [255,0,0,255, 0,255,0,255, 0,0,255,255, 255,255,255,255]}})";

// The same scene with nothing kept (the cache emptied, then restored to `budget`): what a cache
// must reproduce. (One renderer: a second EGL context on this thread would take over the GL.)
Image uncached(GlRenderer& renderer, const Scene& s, size_t budget) {
    renderer.setCacheBudget(0);
    Image image = renderer.render(s).image;
    renderer.setCacheBudget(budget);
    return image;
}

} // namespace

class RenderCacheGLTest : public trompe::testing::GLFixture {};

TEST_F(RenderCacheGLTest, ARepeatIsServedFromTheCachesWithTheSameBytes) {
    renderer->setCacheBudget(size_t(64) << 20);
    Scene s = sceneFrom(scene(triangle, texels));
    Image first = render(s);
    GlRenderer::CacheStats before = renderer->cacheStats();
    Image second = render(s);
    GlRenderer::CacheStats after = renderer->cacheStats();
    EXPECT_EQ(after.meshHits - before.meshHits, 2u) << "the triangle and the torus";
    EXPECT_EQ(after.meshMisses, before.meshMisses);
    EXPECT_EQ(after.textureHits - before.textureHits, 1u);
    EXPECT_EQ(after.textureMisses, before.textureMisses);
    EXPECT_EQ(second.pixels, first.pixels);
    EXPECT_EQ(second.pixels, uncached(*renderer, s, size_t(64) << 20).pixels);
}

TEST_F(RenderCacheGLTest, AChangedMeshTextureOrSamplingIsNeverServedFromTheCache) {
    renderer->setCacheBudget(size_t(64) << 20);
    // One vertex moved by one unit in the last place, one texel changed, another wrap mode, another
    // tessellation: each misses and renders what a renderer without caches renders.
    const std::string moved = R"({"positions": [-1,-1,0, 1,-1,0, 0,1.0000000000000002,0]})";
    const std::string recoloured = R"({"texels": {"width": 2, "height": 2, "rgba8": [255,0,0,255, 0,255,0,255, 0,0,254,255, 255,255,255,255]}})";
    for (const std::string& json : {scene(moved, texels), scene(triangle, recoloured), scene(triangle, texels, "mirrored_repeat"),
                                    scene(R"({"primitive": "sphere", "slices": 13, "stacks": 7})", texels)}) {
        Scene s = sceneFrom(json);
        render(sceneFrom(scene(triangle, texels))); // the original, cached
        GlRenderer::CacheStats before = renderer->cacheStats();
        Image image = render(s);
        GlRenderer::CacheStats after = renderer->cacheStats();
        EXPECT_GE(after.meshMisses + after.textureMisses, before.meshMisses + before.textureMisses + 1) << json;
        EXPECT_EQ(image.pixels, uncached(*renderer, s, size_t(64) << 20).pixels) << json;
    }
}

TEST_F(RenderCacheGLTest, TheBudgetHoldsAndZeroKeepsNothing) {
    renderer->setCacheBudget(size_t(64) << 20);
    for (int slices : {32, 48, 64, 96})
        render(sceneFrom(scene(R"({"primitive": "sphere", "slices": )" + std::to_string(slices) + R"(, "stacks": 32})", texels)));
    size_t full = renderer->cacheStats().bytes;
    EXPECT_GT(full, size_t(100) << 10);
    renderer->setCacheBudget(full / 3);
    EXPECT_LE(renderer->cacheStats().bytes, full / 3);
    uint64_t evictions = renderer->cacheStats().evictions;
    EXPECT_GT(evictions, 0u);
    render(sceneFrom(scene(R"({"primitive": "sphere", "slices": 40, "stacks": 32})", texels)));
    EXPECT_LE(renderer->cacheStats().bytes, full / 3) << "after a frame, back under the budget";
    renderer->setCacheBudget(0);
    EXPECT_EQ(renderer->cacheStats().bytes, 0u);
    GlRenderer::CacheStats before = renderer->cacheStats();
    Scene s = sceneFrom(scene(triangle, texels));
    Image a = render(s), b = render(s);
    EXPECT_EQ(renderer->cacheStats().meshHits, before.meshHits);
    EXPECT_EQ(renderer->cacheStats().bytes, 0u);
    EXPECT_EQ(a.pixels, b.pixels);
    renderer->setCacheBudget(size_t(128) << 20);
}
