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
    phong.allPositional = true;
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

TEST_F(GlStagesGLTest, TargetsAreKeptForTheSameFrameAndLargeOnesAreReleased) {
    gl::RenderTargets targets;
    gl::ColorTarget* a = targets.color(64, 32, 1, GL_RGBA8);
    ASSERT_NE(a, nullptr);
    GLuint fbo = a->fbo.get();
    EXPECT_EQ(glCheckNamedFramebufferStatus(fbo, GL_FRAMEBUFFER), GLenum(GL_FRAMEBUFFER_COMPLETE));
    EXPECT_EQ(targets.color(64, 32, 1, GL_RGBA8), a) << "the same size and format: the same target";
    EXPECT_EQ(targets.color(64, 32, 1, GL_RGBA8)->fbo.get(), fbo);
    gl::ColorTarget* msaa = targets.color(64, 32, 4, GL_RGBA16F);
    ASSERT_NE(msaa, nullptr);
    EXPECT_EQ(msaa->samples, 4);
    EXPECT_TRUE(msaa->resolved) << "an MSAA target has a single-sample one to resolve into";
    targets.releaseLargeColor();
    EXPECT_EQ(targets.color(64, 32, 4, GL_RGBA16F), msaa) << "a small target stays";
    // 4096² RGBA8 at one sample: 4096²·8 bytes = 128 MiB, over the 64 MiB kept.
    gl::ColorTarget* large = targets.color(4096, 4096, 1, GL_RGBA8);
    ASSERT_NE(large, nullptr);
    EXPECT_GT(large->bytes(), gl::RenderTargets::keptBytes);
    GLuint largeFbo = large->fbo.get();
    targets.releaseLargeColor();
    EXPECT_FALSE(glIsFramebuffer(largeFbo)) << "a large target is not held while idle";

    gl::IdTarget& ids = targets.ids(64, 32, false);
    EXPECT_FALSE(ids.normalColor);
    gl::IdTarget& withNormals = targets.ids(64, 32, true);
    EXPECT_TRUE(withNormals.normalColor) << "asking for normals reallocates";
    EXPECT_EQ(&targets.ids(64, 32, false), &withNormals) << "a target with normals serves a frame without";
    EXPECT_EQ(glGetError(), GLenum(GL_NO_ERROR));
}
