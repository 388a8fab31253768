// The GL renderer's units that need a context: the RAII handles (renderer/Gl.h), the program
// cache, the render targets kept across frames.
#include "renderer/gl/ProgramCache.h"
#include "renderer/gl/RenderTargets.h"
#include "support/GLFixture.h"

#include <gtest/gtest.h>

using namespace trompe;

class GlStagesGLTest : public trompe::testing::GLFixture {};

TEST_F(GlStagesGLTest, HandlesDeleteTheirObjectOnceAndMovingEmptiesTheSource) {
    ASSERT_TRUE(renderer); // its context is current on this thread
    GLuint name = 0;
    {
        gl::Buffer a = gl::createBuffer();
        name = a.get();
        ASSERT_NE(name, 0u);
        EXPECT_TRUE(glIsBuffer(name));
        gl::Buffer b = std::move(a);
        EXPECT_EQ(a.get(), 0u) << "moved from: empty";
        EXPECT_FALSE(a);
        EXPECT_EQ(b.get(), name);
        EXPECT_TRUE(glIsBuffer(name)) << "a move deletes nothing";
        gl::Buffer& self = b;
        b = std::move(self);
        EXPECT_EQ(b.get(), name) << "self-assignment keeps the object";
        EXPECT_TRUE(glIsBuffer(name));
    }
    EXPECT_FALSE(glIsBuffer(name)) << "deleted when the last owner goes";

    gl::Framebuffer first = gl::createFramebuffer(), second = gl::createFramebuffer();
    GLuint firstName = first.get(), secondName = second.get();
    first = std::move(second); // the old object of `first` is deleted, the other moves in
    EXPECT_FALSE(glIsFramebuffer(firstName));
    EXPECT_TRUE(glIsFramebuffer(secondName));
    first.reset();
    EXPECT_FALSE(glIsFramebuffer(secondName));
    EXPECT_FALSE(first);
    first.reset(); // twice is harmless
    EXPECT_EQ(glGetError(), GLenum(GL_NO_ERROR));
}

TEST_F(GlStagesGLTest, TheProgramCacheCompilesEachFeatureSetOnce) {
    gl::ProgramCache programs;
    gl::ShaderFeatures phong;
    phong.shading = ShadingMode::Phong;
    phong.lights = 1;
    phong.flags.set(gl::ShaderFlag::AllPositional);
    const gl::ShaderProgram& p = programs.get(phong);
    EXPECT_TRUE(glIsProgram(p.program.get()));
    EXPECT_GE(p.modelFromEye, 0);
    EXPECT_GE(p.lightPosition, 0) << "one light: its uniform array is used";
    EXPECT_EQ(&programs.get(phong), &p) << "the same features, the same program";
    EXPECT_EQ(programs.size(), 1u);
    gl::ShaderFeatures unlit = phong;
    unlit.shading = ShadingMode::Unlit;
    unlit.lights = 0;
    const gl::ShaderProgram& u = programs.get(unlit);
    EXPECT_NE(u.program.get(), p.program.get());
    EXPECT_EQ(u.lightPosition, -1) << "no lights: the light code is compiled out";
    const gl::ShaderProgram& depth = programs.get(gl::objectDepthFeatures(true, false));
    EXPECT_GE(depth.object, 0) << "the object-depth pass writes the object number";
    EXPECT_EQ(programs.size(), 3u);
}

TEST_F(GlStagesGLTest, TargetsAreKeptForTheSameFrameWithinTheirBudgetAndLargeOnesGoWhenIdle) {
    gl::RenderTargets targets;
    gl::ColorTarget* a = targets.color(64, 32, 1);
    ASSERT_NE(a, nullptr);
    GLuint fbo = a->fbo.get();
    EXPECT_EQ(glCheckNamedFramebufferStatus(fbo, GL_FRAMEBUFFER), GLenum(GL_FRAMEBUFFER_COMPLETE));
    EXPECT_EQ(targets.color(64, 32, 1), a) << "the same size and format: the same target";
    EXPECT_EQ(targets.color(64, 32, 1)->fbo.get(), fbo);
    EXPECT_EQ(targets.stats().hits, 2u);
    EXPECT_EQ(targets.stats().allocations, 1u);
    EXPECT_NE(targets.color(32, 64, 1), nullptr);
    EXPECT_FALSE(glIsFramebuffer(fbo)) << "another size: the old target is freed, not served";
    gl::ColorTarget* msaa = targets.color(64, 32, 4, true);
    ASSERT_NE(msaa, nullptr);
    EXPECT_EQ(msaa->samples, 4);
    EXPECT_TRUE(msaa->resolved) << "an MSAA target has a single-sample one to resolve into";
    EXPECT_EQ(targets.stats().allocations, 3u);
    targets.releaseOverBudget();
    EXPECT_FALSE(targets.releaseIdle()) << "a small target stays, idle or not";
    EXPECT_EQ(targets.color(64, 32, 4, true), msaa);
    // Format 1.2's 16-bit colour is a target of its own, RGBA16, twice the colour bytes.
    const size_t eightBitBytes = msaa->bytes();
    gl::ColorTarget* deep = targets.color(64, 32, 4, true, true);
    ASSERT_NE(deep, nullptr);
    EXPECT_TRUE(deep->deep);
    EXPECT_GT(deep->bytes(), eightBitBytes);
    EXPECT_EQ(targets.stats().allocations, 4u);
    GLint internal = 0;
    glGetNamedRenderbufferParameteriv(deep->resolvedColor.get(), GL_RENDERBUFFER_INTERNAL_FORMAT, &internal);
    EXPECT_EQ(internal, GL_RGBA16);

    // 4096² RGBA8 at one sample: 4096²·8 bytes = 128 MiB, within the 1 GiB budget: kept for the
    // next frame of its size, and released once the worker idles.
    gl::ColorTarget* large = targets.color(4096, 4096, 1);
    ASSERT_NE(large, nullptr);
    EXPECT_GT(large->bytes(), gl::RenderTargets::idleKeptBytes);
    GLuint largeFbo = large->fbo.get();
    targets.releaseOverBudget();
    EXPECT_EQ(targets.color(4096, 4096, 1), large) << "within the budget: kept";
    EXPECT_TRUE(targets.releaseIdle());
    EXPECT_FALSE(glIsFramebuffer(largeFbo)) << "a large target is not held while idle";
    EXPECT_EQ(targets.stats().bytes, 0u);
    // Over the budget: it goes after its frame.
    targets.setBudget(size_t(32) << 20);
    large = targets.color(4096, 4096, 1);
    ASSERT_NE(large, nullptr);
    largeFbo = large->fbo.get();
    targets.releaseOverBudget();
    EXPECT_FALSE(glIsFramebuffer(largeFbo)) << "over the budget: not kept";
    targets.setBudget(size_t(1) << 30);

    // The readback buffer: a recycled image's, for a frame of about its size only.
    std::vector<uint8_t> pixels(size_t(8) << 20, 7);
    const uint8_t* data = pixels.data();
    targets.recycle(std::move(pixels));
    EXPECT_EQ(targets.stats().bytes, size_t(8) << 20);
    std::vector<uint8_t> small = targets.takePixels(size_t(1) << 20);
    EXPECT_EQ(small.capacity(), 0u) << "8 MiB, far bigger than 1 MiB: not given to a small frame";
    EXPECT_EQ(targets.stats().bytes, 0u) << "and dropped: one spare is kept, the last frame's";
    targets.recycle(std::vector<uint8_t>(size_t(8) << 20));
    targets.dropPixelsUnlike(size_t(8) << 20);
    EXPECT_EQ(targets.stats().bytes, size_t(8) << 20) << "a frame of its size keeps it";
    targets.dropPixelsUnlike(size_t(1) << 20);
    EXPECT_EQ(targets.stats().bytes, 0u) << "a frame of another size lets it go before it builds its meshes";
    pixels.assign(1000, 7);
    data = pixels.data();
    targets.recycle(std::move(pixels));
    std::vector<uint8_t> same = targets.takePixels(1000);
    EXPECT_EQ(same.data(), data) << "the same size: the same buffer";
    EXPECT_EQ(same.size(), 1000u) << "as it is: readColor overwrites every byte (RendererGLTest.AKeptTarget...)";
    targets.recycle(std::move(same));
    std::vector<uint8_t> smaller = targets.takePixels(600);
    EXPECT_EQ(smaller.capacity(), 1000u) << "about the size: the same buffer";
    EXPECT_TRUE(smaller.empty()) << "of another size, its contents go";

    gl::IdTarget& ids = targets.ids(64, 32, false);
    EXPECT_FALSE(ids.normalColor);
    gl::IdTarget& withNormals = targets.ids(64, 32, true);
    EXPECT_TRUE(withNormals.normalColor) << "asking for normals reallocates";
    EXPECT_EQ(&targets.ids(64, 32, false), &withNormals) << "a target with normals serves a frame without";
    EXPECT_EQ(glGetError(), GLenum(GL_NO_ERROR));
}
