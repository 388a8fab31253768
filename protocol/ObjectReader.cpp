#include "ObjectReader.h"

#include <algorithm>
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

// Why an unknown key is not a typo: the fields of format 1.2 (SCENE-FORMAT.md, §Version 1.2), which
// this build reads as reserved until they land, by where they stand.
std::string laterVersionNote(const std::string& pointer, const std::string& key) {
    auto parent = [&](const char* collection) { // "/lights/3" for "lights"
        std::string prefix = std::string("/") + collection + "/";
        return pointer.rfind(prefix, 0) == 0 && pointer.find('/', prefix.size()) == std::string::npos;
    };
    auto oneOf = [&](std::initializer_list<const char*> keys) { return std::any_of(keys.begin(), keys.end(), [&](const char* k) { return key == k; }); };
    bool textureSource = pointer.rfind("/textures/", 0) == 0 && pointer.size() > 7 && pointer.compare(pointer.size() - 7, 7, "/source") == 0;
    if ((pointer.empty() && key == "environment") || (parent("materials") && oneOf({"normal_texture", "normal_scale", "environment"})) ||
        (textureSource && key == "cube"))
        return "\"" + key + "\" is reserved for a later version of the format (1.2), which this build does not support yet";
    return "";
}

} // namespace trompe::parsing
