// The example scenes of examples/, embedded at build time, served at /v1/examples.
#pragma once

#include <string>
#include <vector>

namespace trompe {

struct Example {
    std::string name;
    std::string json;
};

const std::vector<Example>& examples();

} // namespace trompe
