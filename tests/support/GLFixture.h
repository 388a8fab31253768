// The fixture of the *GLTest suites: one GlRenderer (one EGL context) per suite, renders that
// expect no error and no NaN (NaNs are counted where colours are read back as floats).
#pragma once

#include "renderer/GlRenderer.h"

#include <gtest/gtest.h>

#include <memory>

namespace trompe::testing {

class GLFixture : public ::testing::Test {
protected:
    static void SetUpTestSuite() { renderer = std::make_unique<GlRenderer>(); }
    static void TearDownTestSuite() { renderer.reset(); }

    static Image render(const Scene& scene) {
        RenderResult r = renderer->render(scene);
        EXPECT_FALSE(r.problem.has_value()) << (r.problem ? r.problem->detail : "");
        return r.image;
    }

    static inline std::unique_ptr<GlRenderer> renderer;
};

} // namespace trompe::testing
