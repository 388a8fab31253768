// The job glue (server/RenderJob.h) against a fake renderer, without GL: what runJob does with a
// body, a renderer's image or failure, and the budgets, independently of how pixels are made.
#include "server/RenderJob.h"

#include "assets/PngCodec.h"
#include "protocol/CanonicalScene.h"
#include "protocol/Hash.h"
#include "protocol/SceneParser.h"

#include <gtest/gtest.h>

#include <optional>
#include <string>

namespace trompe {
namespace {

// Gives a gradient of the scene's size, or the failure it is told to give; counts its calls.
class FakeRenderer : public Renderer {
public:
    std::optional<Problem> problem;
    int calls = 0;
    Scene last;

    RenderResult render(const Scene& scene) override {
        ++calls;
        last = scene;
        RenderResult r;
        if (problem) {
            r.problem = problem;
            return r;
        }
        r.image = Image{scene.output.width, scene.output.height, 4, std::vector<uint8_t>(size_t(scene.output.width) * scene.output.height * 4)};
        for (int y = 0; y < scene.output.height; ++y)
            for (int x = 0; x < scene.output.width; ++x) {
                uint8_t* p = r.image.pixels.data() + (size_t(y) * scene.output.width + x) * 4;
                p[0] = uint8_t(x), p[1] = uint8_t(y), p[2] = uint8_t(x ^ y), p[3] = 255;
            }
        r.timings.drawMs = 1.5;
        return r;
    }
    std::string description() const override { return "fake"; }
};

const std::string scene = R"({"version": 1, "output": {"width": 32, "height": 16},
  "meshes": {"ball": {"primitive": "sphere"}}, "objects": [{"mesh": "ball"}]})";

TEST(RenderJobTest, AValidSceneGivesTheRenderersPixelsAsAPngWithTheScenesHash) {
    FakeRenderer fake;
    JobResult job = runJob(fake, scene);
    ASSERT_EQ(job.status(), 200) << job.problems.front().title;
    EXPECT_EQ(fake.calls, 1);
    EXPECT_EQ(job.width, 32);
    EXPECT_EQ(job.height, 16);
    EXPECT_DOUBLE_EQ(job.stages.drawMs, 1.5) << "the renderer's timings are passed on";
    Expected<Image> png = decodePng(job.png);
    ASSERT_TRUE(png);
    ASSERT_EQ(png->width, 32);
    ASSERT_EQ(png->height, 16);
    EXPECT_EQ(png->pixels, fake.render(fake.last).image.pixels) << "the PNG holds exactly the renderer's pixels";
    ParseResult parsed = parseScene(scene);
    ASSERT_TRUE(parsed.ok());
    EXPECT_EQ(job.sceneHash, hashHex(canonicalSceneJson(*parsed.value)));
}

TEST(RenderJobTest, AnInvalidSceneNeverReachesTheRendererAndKeepsItsPointer) {
    FakeRenderer fake;
    JobResult job = runJob(fake, R"({"version": 1, "output": {"width": 0}, "meshes": {}, "objects": []})");
    EXPECT_EQ(job.status(), 422);
    ASSERT_FALSE(job.problems.empty());
    EXPECT_EQ(job.problems[0].pointer, "/output/width");
    EXPECT_EQ(fake.calls, 0);

    JobResult notJson = runJob(fake, "{\"version\": 1,");
    EXPECT_EQ(notJson.status(), 400);
    ASSERT_TRUE(notJson.byteOffset);
    EXPECT_EQ(fake.calls, 0);
}

TEST(RenderJobTest, TheRenderersFailureIsTheAnswerWithItsStatusAndPointer) {
    FakeRenderer fake;
    fake.problem = Problem{.pointer = "/output", .detail = "the framebuffer cannot be allocated", .status = 503, .type = "unavailable"};
    JobResult job = runJob(fake, scene);
    EXPECT_EQ(job.status(), 503);
    ASSERT_EQ(job.problems.size(), 1u);
    EXPECT_EQ(job.problems[0].pointer, "/output");
    EXPECT_NE(job.problems[0].detail.find("cannot be allocated"), std::string::npos) << job.problems[0].detail;
    EXPECT_TRUE(job.png.empty());

    fake.problem = Problem{"/textures/bricks/source", "texture bricks: not a PNG"};
    JobResult bad = runJob(fake, scene);
    EXPECT_EQ(bad.status(), 422);
    ASSERT_EQ(bad.problems.size(), 1u);
    EXPECT_EQ(bad.problems[0].pointer, "/textures/bricks/source");
}

TEST(RenderJobTest, AScenePastTheMemoryBudgetIsRefusedBeforeTheRendererRuns) {
    FakeRenderer fake;
    const std::string big = R"({"version": 1, "output": {"width": 4096, "height": 4096, "samples": 4},
      "meshes": {"ball": {"primitive": "sphere"}}, "objects": [{"mesh": "ball"}]})";
    JobResult job = runJob(fake, big, JobLimits{size_t(64) << 20});
    EXPECT_EQ(job.status(), 422);
    ASSERT_FALSE(job.problems.empty());
    EXPECT_EQ(job.problems[0].pointer, "/output") << job.problems[0].detail;
    EXPECT_EQ(fake.calls, 0);
    EXPECT_EQ(runJob(fake, big).status(), 200) << "no budget, no refusal";
    EXPECT_EQ(fake.calls, 1);
}

} // namespace
} // namespace trompe
