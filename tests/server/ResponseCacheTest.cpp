// The response cache's rules without a server: exact keys, least recently used out, the budget.
#include "server/ResponseCache.h"
#include "server/Router.h"

#include <gtest/gtest.h>

using namespace trompe;

namespace {
CachedRender render(const std::string& scene, size_t pngBytes) {
    return CachedRender{scene, std::string(pngBytes, 'p'), 8, 8, "llvmpipe"};
}
} // namespace

TEST(ResponseCacheTest, FindsByTheExactBodySceneOrEtagOnly) {
    ResponseCache cache(1 << 20);
    cache.insert("{\"a\": 1}", render("scene-a", 100), "etag-a");
    ASSERT_TRUE(cache.findBody("{\"a\": 1}"));
    EXPECT_EQ(cache.findBody("{\"a\": 1}")->canonicalScene, "scene-a");
    EXPECT_FALSE(cache.findBody("{\"a\": 1} ")) << "a body differing by one byte is another body";
    EXPECT_FALSE(cache.findBody("{\"a\": 2}"));
    EXPECT_TRUE(cache.findScene("scene-a"));
    EXPECT_FALSE(cache.findScene("scene-b"));
    EXPECT_TRUE(cache.findEtag("etag-a"));
    EXPECT_FALSE(cache.findEtag("etag-b"));
    // Another spelling of the same scene joins its entry.
    cache.insert("{\"a\":1}", render("scene-a", 100), "etag-a");
    EXPECT_EQ(cache.entries(), 1u);
    EXPECT_TRUE(cache.findBody("{\"a\":1}"));
}

TEST(ResponseCacheTest, EvictsTheLeastRecentlyUsedPastItsBudget) {
    ResponseCache cache(3000);
    cache.insert("a", render("A", 800), "ea");
    cache.insert("b", render("B", 800), "eb");
    ASSERT_EQ(cache.entries(), 2u);
    EXPECT_TRUE(cache.findScene("A")); // A is now the most recent
    cache.insert("c", render("C", 800), "ec");
    EXPECT_EQ(cache.entries(), 2u);
    EXPECT_FALSE(cache.findEtag("eb")) << "B was the least recently used";
    EXPECT_FALSE(cache.findBody("b"));
    EXPECT_TRUE(cache.findEtag("ea"));
    EXPECT_TRUE(cache.findEtag("ec"));
    EXPECT_EQ(cache.evictions, 1u);
    EXPECT_LE(cache.bytes(), cache.budget());
    // One larger than the whole budget is not kept, and evicts nothing.
    cache.insert("d", render("D", 5000), "ed");
    EXPECT_FALSE(cache.findScene("D"));
    EXPECT_EQ(cache.entries(), 2u);
}

TEST(ResponseCacheTest, AnEvictedEntryTakesEveryBodyThatNamedIt) {
    ResponseCache cache(2500);
    cache.insert("a1", render("A", 800), "ea");
    cache.insert("a2", render("A", 800), "ea");
    cache.insert("b", render("B", 800), "eb");
    cache.insert("c", render("C", 800), "ec"); // A is the oldest
    EXPECT_FALSE(cache.findBody("a1"));
    EXPECT_FALSE(cache.findBody("a2"));
    EXPECT_TRUE(cache.findBody("c"));
}

TEST(ResponseCacheTest, IfNoneMatchUsesTheWeakComparisonAndLists) {
    EXPECT_TRUE(ifNoneMatchMatches("\"abc\"", "\"abc\""));
    EXPECT_TRUE(ifNoneMatchMatches("W/\"abc\"", "\"abc\""));
    EXPECT_TRUE(ifNoneMatchMatches("\"x\", \"abc\"", "\"abc\""));
    EXPECT_TRUE(ifNoneMatchMatches(" * ", "\"abc\""));
    EXPECT_FALSE(ifNoneMatchMatches("\"abcd\"", "\"abc\""));
    EXPECT_FALSE(ifNoneMatchMatches("abc", "\"abc\"")) << "an entity tag is quoted";
    EXPECT_FALSE(ifNoneMatchMatches("", "\"abc\""));
    EXPECT_FALSE(ifNoneMatchMatches(",,", "\"abc\""));
}
