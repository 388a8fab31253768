// Problems as the readers collect them (internal to protocol/): every reader reports into one
// list and keeps going, so that a client sees everything wrong at once, in document order.
#pragma once

#include "JsonReader.h"
#include "Problem.h"

#include <string>
#include <string_view>
#include <vector>

namespace trompe::parsing {

constexpr size_t maxProblems = 100;

class Problems {
public:
    void add(std::string pointer, std::string detail) {
        if (list_.size() >= maxProblems) return;
        list_.push_back({std::move(pointer), std::move(detail)});
    }
    bool empty() const { return list_.empty(); }
    std::vector<Problem>& list() { return list_; }

private:
    std::vector<Problem> list_;
};

// A pointer one level down.
std::string join(const std::string& pointer, std::string_view key);
std::string join(const std::string& pointer, size_t index);

// "/meshes/ball/radius" → "meshes/ball/radius", for messages that name the place.
std::string place(const std::string& pointer);

// The problems sorted by where their pointers lead in the document (stable for equal places; a
// parent, as for a missing key, before its children).
std::vector<Problem> inDocumentOrder(const json& doc, std::vector<Problem> problems);

} // namespace trompe::parsing
