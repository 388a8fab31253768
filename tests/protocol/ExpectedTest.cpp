// protocol/Expected.h: the one result type for expected failures.
#include "protocol/Expected.h"
#include "protocol/Problem.h"

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <variant>

using namespace trompe;

namespace {

Expected<int> half(int x) {
    if (x % 2) return unexpected("odd: " + std::to_string(x));
    return x / 2;
}

Expected<void, Problem> positive(int x) {
    if (x <= 0) return unexpected(Problem{"/x", "not positive"});
    return {};
}

} // namespace

TEST(ExpectedTest, AValueOrItsReason) {
    Expected<int> four = half(8);
    ASSERT_TRUE(four);
    EXPECT_TRUE(four.has_value());
    EXPECT_EQ(*four, 4);
    EXPECT_EQ(four.value_or(-1), 4);
    Expected<int> odd = half(7);
    ASSERT_FALSE(odd);
    EXPECT_EQ(odd.error(), "odd: 7");
    EXPECT_EQ(odd.value_or(-1), -1);
    EXPECT_THROW((void)odd.value(), std::bad_variant_access) << "no value: as std::expected, an exception, never garbage";
}

TEST(ExpectedTest, AStringValueAndAStringReasonStayApart) {
    Expected<std::string> text = std::string("unexpected");
    ASSERT_TRUE(text) << "a value that reads like an error is still a value";
    EXPECT_EQ(*text, "unexpected");
    Expected<std::string> failed = unexpected("why");
    ASSERT_FALSE(failed);
    EXPECT_EQ(failed.error(), "why");
}

TEST(ExpectedTest, MoveOnlyValuesAndVoid) {
    Expected<std::unique_ptr<int>> owned = std::make_unique<int>(3);
    ASSERT_TRUE(owned);
    std::unique_ptr<int> taken = std::move(owned).value();
    EXPECT_EQ(*taken, 3);
    EXPECT_TRUE(positive(1));
    Expected<void, Problem> no = positive(0);
    ASSERT_FALSE(no);
    EXPECT_EQ(no.error().pointer, "/x");
}
