#include "Negotiation.h"

#include "FieldText.h"

#include <algorithm>
#include <string>

namespace trompe {

double qualityOf(std::string_view accept, std::string_view type, std::string_view subtype) {
    double q = 0;
    int specificity = -1;
    std::string_view rest = accept;
    while (!rest.empty()) {
        size_t comma = rest.find(',');
        std::string item(rest.substr(0, comma));
        rest = comma == std::string_view::npos ? std::string_view{} : rest.substr(comma + 1);
        std::string range = mediaType(item);
        double itemQ = 1;
        size_t qPos = lower(item).find(";q=");
        if (qPos == std::string::npos) qPos = lower(item).find("; q=");
        if (qPos != std::string::npos) {
            std::string value = item.substr(item.find('=', qPos) + 1);
            try {
                itemQ = std::clamp(std::stod(value), 0.0, 1.0);
            } catch (...) {
                itemQ = 0;
            }
        }
        size_t slash = range.find('/');
        if (slash == std::string::npos) continue;
        std::string t = range.substr(0, slash), st = range.substr(slash + 1);
        int spec = -1;
        if (t == type && st == subtype)
            spec = 2;
        else if (t == type && st == "*")
            spec = 1;
        else if (t == "*" && st == "*")
            spec = 0;
        if (spec > specificity) specificity = spec, q = itemQ;
    }
    return q;
}

std::optional<Representation> negotiate(std::string_view accept) {
    if (trim(accept).empty()) return Representation::Png;
    double png = qualityOf(accept, "image", "png"), js = qualityOf(accept, "application", "json");
    if (png <= 0 && js <= 0) return std::nullopt;
    return js > png ? Representation::Json : Representation::Png;
}

std::optional<Representation> negotiateSeveral(std::string_view accept) {
    if (trim(accept).empty()) return Representation::Json;
    double js = qualityOf(accept, "application", "json"), multipart = qualityOf(accept, "multipart", "mixed");
    if (js <= 0 && multipart <= 0) return std::nullopt;
    return multipart > js ? Representation::Multipart : Representation::Json;
}

Response notAcceptableFor(bool severalImages) {
    return problemResponse(406, "not-acceptable", "No acceptable representation",
                           {{"", severalImages ? "this scene gives several images (views or output.buffers), answered as application/json or multipart/mixed; "
                                                 "image/png is offered only for a single colour image"
                                               : "this scene gives one image, answered as image/png or application/json"}});
}

} // namespace trompe
