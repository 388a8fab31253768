// Frames and results between server and worker survive the round trip; garbage is refused.
#include "server/WorkerProtocol.h"

#include <gtest/gtest.h>

using namespace trompe;

TEST(WorkerProtocolTest, HeaderRoundTripAndBadMagic) {
    std::string h = worker::encodeHeader(worker::Kind::Render, 123456789012ull);
    ASSERT_EQ(h.size(), worker::headerSize);
    auto decoded = worker::decodeHeader(reinterpret_cast<const uint8_t*>(h.data()));
    ASSERT_TRUE(decoded);
    EXPECT_EQ(decoded->kind, worker::Kind::Render);
    EXPECT_EQ(decoded->length, 123456789012ull);
    h[0] = 'X';
    EXPECT_FALSE(worker::decodeHeader(reinterpret_cast<const uint8_t*>(h.data())));
}

TEST(WorkerProtocolTest, ResultRoundTripKeepsBinaryPng) {
    JobResult job;
    job.problems = {{.pointer = "/a", .detail = "bad \"quoted\"\nline", .status = 504, .type = "deadline-exceeded", .title = "t"}};
    job.byteOffset = 7;
    job.png = std::string("\x89PNG\r\n\x1a\n\0\n", 10);
    job.stages.drawMs = 1.5;
    std::string hash;
    JobResult back;
    ASSERT_TRUE(worker::decodeResult(worker::encodeResult(job, "h1"), back, hash));
    EXPECT_EQ(back.status(), 504);
    EXPECT_EQ(back.problems[0].detail, job.problems[0].detail);
    EXPECT_EQ(back.problems[0].type, "deadline-exceeded");
    EXPECT_EQ(back.problems[0].title, "t");
    EXPECT_EQ(back.byteOffset, 7u);
    EXPECT_EQ(back.png, job.png);
    EXPECT_EQ(back.stages.drawMs, 1.5);
    EXPECT_EQ(hash, "h1");
    EXPECT_FALSE(worker::decodeResult("not json\n", back, hash));
    EXPECT_FALSE(worker::decodeResult("no newline", back, hash));
}
