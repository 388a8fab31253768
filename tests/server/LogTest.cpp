// The W3C traceparent parser behind the logs' trace ids.
#include "server/Log.h"

#include <gtest/gtest.h>

using namespace trompe;

TEST(LogTest, TraceparentAsW3CWritesIt) {
    EXPECT_EQ(traceIdOf("00-4bf92f3577b34da6a3ce929d0e0e4736-00f067aa0ba902b7-01"), "4bf92f3577b34da6a3ce929d0e0e4736");
    EXPECT_EQ(traceIdOf("01-4bf92f3577b34da6a3ce929d0e0e4736-00f067aa0ba902b7-01-later"), "4bf92f3577b34da6a3ce929d0e0e4736") << "a later version may append";
    EXPECT_EQ(traceIdOf(""), "");
    EXPECT_EQ(traceIdOf("00-4bf92f3577b34da6a3ce929d0e0e4736-00f067aa0ba902b7-01-x"), "") << "version 00 has exactly 55 characters";
    EXPECT_EQ(traceIdOf("ff-4bf92f3577b34da6a3ce929d0e0e4736-00f067aa0ba902b7-01"), "") << "version ff is invalid";
    EXPECT_EQ(traceIdOf("00-00000000000000000000000000000000-00f067aa0ba902b7-01"), "") << "an all-zero trace id";
    EXPECT_EQ(traceIdOf("00-4bf92f3577b34da6a3ce929d0e0e4736-0000000000000000-01"), "") << "an all-zero parent id";
    EXPECT_EQ(traceIdOf("00-4BF92F3577B34DA6A3CE929D0E0E4736-00f067aa0ba902b7-01"), "") << "lower-case hex only";
    EXPECT_EQ(traceIdOf("00-4bf92f3577b34da6a3ce929d0e0e473-600f067aa0ba902b7-01"), "") << "misplaced dashes";
}
