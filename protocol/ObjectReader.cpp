#include "ObjectReader.h"

#include <sstream>

namespace trompe::parsing {

const char* typeName(const json& v) {
    switch (v.type()) {
    case json::value_t::null:
        return "null";
    case json::value_t::boolean:
        return "a boolean";
    case json::value_t::string:
        return "a string";
    case json::value_t::array:
        return "an array";
    case json::value_t::object:
        return "an object";
    case json::value_t::binary:
        return "binary";
    case json::value_t::discarded:
        return "discarded";
    default:
        return "a number";
    }
}

std::string formatNumber(double x) {
    std::ostringstream s;
    s << x;
    return s.str();
}

bool isInteger(const json& v) {
    if (v.is_number_integer()) return true;
    if (!v.is_number_float()) return false;
    double d = v.get<double>();
    return std::isfinite(d) && d == std::floor(d) && std::fabs(d) < 9.0e15;
}

// Why an unknown key is not a typo: the names the format reserves for later versions
// (SCENE-FORMAT.md, Conformance), by where they stand.
std::string laterVersionNote(const std::string& pointer, const std::string& key) {
    auto parent = [&](const char* collection) { // "/lights/3" for "lights"
        std::string prefix = std::string("/") + collection + "/";
        return pointer.rfind(prefix, 0) == 0 && pointer.find('/', prefix.size()) == std::string::npos;
    };
    if ((pointer == "/output" && key == "bit_depth") || (parent("lights") && key == "shadows") || (parent("materials") && key == "alpha_mode") ||
        (parent("objects") && key == "instances"))
        return "\"" + key + "\" is reserved for a later version of the format";
    return "";
}

} // namespace trompe::parsing
