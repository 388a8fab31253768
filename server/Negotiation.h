// Content negotiation (RFC 9110 §12.5.1): which representation of a render the Accept field prefers.
#pragma once

#include "Responses.h"

#include <optional>
#include <string_view>

namespace trompe {

enum class Representation { Png, Json, Multipart };

// Content negotiation by q-values between image/png and application/json; ties go to PNG;
// nullopt when neither is acceptable (406).
std::optional<Representation> negotiate(std::string_view accept);
// For a scene with several images (format 1.1): application/json or multipart/mixed, ties to JSON;
// nullopt when neither is acceptable (image/png is not offered).
std::optional<Representation> negotiateSeveral(std::string_view accept);

// The q of the most specific range of `accept` matching type/subtype (RFC 9110 §12.5.1).
double qualityOf(std::string_view accept, std::string_view type, std::string_view subtype);

// The 406 for a scene's answer whose representations Accept refuses: a scene with several
// images is offered as JSON or multipart, one image as PNG or JSON.
Response notAcceptableFor(bool severalImages);

} // namespace trompe
