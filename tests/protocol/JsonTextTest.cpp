// JSON text that never throws (protocol/JsonText.h) and the value count that guards the DOM
// (protocol/JsonScan.h), against nlohmann's own reading of the same documents.
#include "protocol/JsonText.h"
#include "protocol/CompareRequest.h"
#include "protocol/JsonScan.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <functional>
#include <random>
#include <string>

using namespace trompe;
using nlohmann::json;

namespace {

size_t valuesOf(const json& j) {
    size_t n = 1;
    if (j.is_array() || j.is_object())
        for (const auto& item : j) n += valuesOf(item);
    return n;
}

} // namespace

TEST(JsonTextTest, InvalidUtf8IsReplacedNotThrown) {
    json j = {{"detail", std::string("unknown keyword \"p\xffroperty\"")}, {"path", std::string("/nope\xc3")}};
    EXPECT_THROW((void)j.dump(), json::type_error) << "what nlohmann does by default, and what ended the server";
    std::string text = jsonText(j);
    json back = json::parse(text);
    EXPECT_EQ(back["detail"], "unknown keyword \"p\xEF\xBF\xBDroperty\"");
    EXPECT_EQ(back["path"], "/nope\xEF\xBF\xBD");
    EXPECT_EQ(jsonText(json("é ✓ 𝄞")), "\"é ✓ 𝄞\"") << "valid UTF-8 is kept as it is";
}

TEST(JsonTextTest, ValidUtf8KeepsEveryValidSequenceAndReplacesEachBadByte) {
    EXPECT_EQ(validUtf8("plain"), "plain");
    EXPECT_EQ(validUtf8("\xc3\xa9"), "\xc3\xa9");                 // é
    EXPECT_EQ(validUtf8("\xf0\x9d\x84\x9e"), "\xf0\x9d\x84\x9e"); // U+1D11E
    const std::string fffd = "\xEF\xBF\xBD";
    EXPECT_EQ(validUtf8("\xff"), fffd);
    EXPECT_EQ(validUtf8("\xc0\xaf"), fffd + fffd) << "an overlong encoding";
    EXPECT_EQ(validUtf8("\xed\xa0\x80"), fffd + fffd + fffd) << "a surrogate";
    EXPECT_EQ(validUtf8("\xf4\x90\x80\x80"), fffd + fffd + fffd + fffd) << "past U+10FFFF";
    EXPECT_EQ(validUtf8("a\xe2\x82"), "a" + fffd + fffd) << "a truncated sequence";
}

TEST(JsonTextTest, PrintableEscapesControlsAndCuts) {
    EXPECT_EQ(printable("GET /a\r\nforged 200"), "GET /a\\x0D\\x0Aforged 200");
    EXPECT_EQ(printable(std::string(300, 'a'), 10), "aaaaaaaaaa...");
    EXPECT_EQ(printable("\xff"), "\xEF\xBF\xBD");
}

TEST(JsonScanTest, CountsEveryValueAsNlohmannDoes) {
    const char* documents[] = {
        "0",
        "[]",
        "{}",
        R"({"a": [1, 2.5e3, -0, true, false, null], "b": {"c": "x,y]:{\"z\\\\", "d": []}, "e": "\\u00e9"})",
        R"([[[]], {}, [{}], "", "\"", -1.5E-7])",
        R"({"version": 1, "meshes": {"b": {"primitive": "sphere"}}, "objects": [{"mesh": "b"}], "extras": [0,0,0,0]})",
    };
    for (const char* text : documents) EXPECT_EQ(countJsonValues(text).total, valuesOf(json::parse(text))) << text;
    // Random documents, pretty-printed and compact.
    std::mt19937 random(7);
    std::function<json(int)> make = [&](int depth) -> json {
        int kind = int(random() % (depth > 4 ? 4 : 6));
        if (kind == 0) return int(random() % 1000) - 500;
        if (kind == 1) return double(random()) / 7.0;
        if (kind == 2) return std::string(random() % 5, ",:[]{}\"\\ a"[random() % 11]);
        if (kind == 3) return random() % 2 == 0 ? json(nullptr) : json(true);
        json c = kind == 4 ? json::array() : json::object();
        for (int i = 0, n = int(random() % 5); i < n; ++i) {
            if (kind == 4)
                c.push_back(make(depth + 1));
            else
                c["k" + std::to_string(i) + std::string(random() % 3, ',')] = make(depth + 1);
        }
        return c;
    };
    for (int i = 0; i < 200; ++i) {
        json j = make(0);
        EXPECT_EQ(countJsonValues(j.dump()).total, valuesOf(j)) << j.dump();
        EXPECT_EQ(countJsonValues(j.dump(2)).total, valuesOf(j)) << j.dump(2);
    }
}

// The server counts a body as it arrives: any split of the text gives the count of the whole,
// splits inside strings, escapes, numbers and keys included.
TEST(JsonScanTest, FedInPiecesItCountsAsTheWholeText) {
    std::mt19937 random(11);
    const std::string texts[] = {
        R"({"a": [1, 2.5e3, -0, true, false, null], "b": {"c": "x,y]:{\"z\\\\", "d": []}, "e\"q": "\u00e9", "extras": [0, 0, 0, 12345]})",
        R"({"version": 1, "meshes": {"b": {"primitive": "sphere"}}, "objects": [{"mesh": "b"}], "a\\": "\\\\\"", "extras": [[0], [1, 2]]})",
    };
    for (const std::string& text : texts) {
        ValueCount whole = countJsonValues(text);
        for (int trial = 0; trial < 300; ++trial) {
            JsonValueCounter counter;
            size_t at = 0;
            while (at < text.size()) {
                size_t n = std::min(text.size() - at, size_t(random() % 4));
                counter.feed(std::string_view(text).substr(at, n));
                at += n;
            }
            ValueCount pieces = counter.count();
            ASSERT_EQ(pieces.total, whole.total) << text;
            ASSERT_EQ(pieces.biggestKey, whole.biggestKey) << text;
            ASSERT_EQ(pieces.biggest, whole.biggest) << text;
        }
    }
    // The count so far is a lower bound, usable before the text has all arrived.
    JsonValueCounter counter;
    counter.feed(R"({"extras": [0, 0, 0,)");
    EXPECT_EQ(counter.total(), 5u);
    EXPECT_EQ(counter.count().biggestKey, "extras");
}

// An OBJ mesh's text is one long string of "\n" escapes; escaped quotes and backslashes too must
// not end it. (The scan once searched to the string's end again after every escape: quadratic,
// 12 s for a 2 MB body; bench/escaped-strings.py measures it.)
TEST(JsonScanTest, AStringDenseWithEscapesIsOneValueWholeOrInPieces) {
    std::string data;
    for (int k = 0; k < 200000; ++k) data += k % 7 == 0 ? "\\\"" : k % 5 == 0 ? "\\\\" : "v 1 2 3\\n";
    const std::string text = R"({"version": 1, "meshes": {"s": {"format": "obj", "data": ")" + data + R"("}}, "objects": [1, 2]})";
    ValueCount whole = countJsonValues(text);
    EXPECT_EQ(whole.total, valuesOf(json::parse(text)));
    EXPECT_EQ(whole.total, 9u);
    JsonValueCounter counter;
    for (size_t at = 0; at < text.size(); at += 65536) counter.feed(std::string_view(text).substr(at, 65536));
    EXPECT_EQ(counter.count().total, whole.total);
    EXPECT_EQ(counter.count().biggestKey, whole.biggestKey);
}

TEST(JsonScanTest, NamesTheTopLevelMemberHoldingTheMost) {
    ValueCount c = countJsonValues(R"({"version": 1, "meshes": {"a": [1, 2]}, "extras": [0, 0, 0, 0, 0], "objects": []})");
    EXPECT_EQ(c.total, 13u);
    EXPECT_EQ(c.biggestKey, "extras");
    EXPECT_EQ(c.biggest, 6u) << "the array and its five numbers";
}

TEST(JsonScanTest, TheParseBudgetRefusesADocumentBeforeBuildingIt) {
    std::string scene = R"({"version": 1, "meshes": {"b": {"primitive": "sphere"}}, "objects": [{"mesh": "b"}], "extras": [0,0,0,0,0,0,0,0]})";
    EXPECT_TRUE(parseScene(scene, ParseBudget{17}).ok()) << "17 values fit 17";
    ParseResult refused = parseScene(scene, ParseBudget{16});
    ASSERT_EQ(refused.status(), 422);
    EXPECT_EQ(refused.problems.front().type, "over-budget");
    EXPECT_EQ(refused.problems.front().pointer, "/extras");
    EXPECT_NE(refused.problems.front().detail.find("17 JSON values"), std::string::npos) << refused.problems.front().detail;
    // Not JSON at all is still what the parser says (the scan does not judge syntax).
    EXPECT_EQ(parseScene("{\"a\": [1, 2", ParseBudget{100}).status(), 400);
    EXPECT_EQ(parseCompareRequest(R"({"expected": "x", "actual": "y", "extras": [1, 2, 3, 4, 5, 6]})", ParseBudget{5}).status(), 422);
}
