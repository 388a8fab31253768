#include "OpenApiDocument.h"

#include "protocol/JsonText.h"
#include "protocol/Schema.h"
#include "server/StaticText.h"

#include <nlohmann/json.hpp>

#include <functional>

namespace trompe {

using nlohmann::json;

const std::string& openapiDocument() {
    static const std::string text = [] {
        json scene = json::parse(schemaText);
        scene.erase("$schema"); // the OpenAPI 3.1 dialect is 2020-12 already
        scene.erase("$id");     // its $defs are reached by JSON Pointer from the document's root
        std::function<void(json&)> point = [&](json& j) {
            if (j.is_array())
                for (json& v : j) point(v);
            if (!j.is_object()) return;
            for (auto& [key, value] : j.items()) {
                if (key == "$ref" && value.is_string()) {
                    const std::string& ref = value.get_ref<const std::string&>();
                    if (ref.rfind("#/$defs/", 0) == 0)
                        value = "#/components/schemas/Scene/$defs/" + ref.substr(8);
                    else if (ref == "/v1/schema")
                        value = "#/components/schemas/Scene";
                } else {
                    point(value);
                }
            }
        };
        json doc = json::parse(openapiText);
        point(doc);
        point(scene);
        doc["components"]["schemas"]["Scene"] = std::move(scene);
        return jsonText(doc, 2) + "\n";
    }();
    return text;
}

} // namespace trompe
