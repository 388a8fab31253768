#include "Problems.h"

#include <algorithm>
#include <cstdlib>
#include <utility>

namespace trompe {

std::string escapePointerToken(std::string_view token) {
    std::string out;
    out.reserve(token.size());
    for (char c : token) {
        if (c == '~')
            out += "~0";
        else if (c == '/')
            out += "~1";
        else
            out += c;
    }
    return out;
}

namespace parsing {

std::string join(const std::string& pointer, std::string_view key) {
    return pointer + "/" + escapePointerToken(key);
}
std::string join(const std::string& pointer, size_t index) {
    return pointer + "/" + std::to_string(index);
}

std::string place(const std::string& pointer) {
    return pointer.empty() ? "scene" : pointer.substr(1);
}

namespace {

// Where a pointer's value sits in the document, as the member/element index at each level, so that
// problems can be listed in document order (a parent, as for a missing key, before its children).
std::vector<size_t> documentPosition(const json& doc, const std::string& pointer) {
    std::vector<size_t> position;
    const json* node = &doc;
    size_t start = 1;
    while (start <= pointer.size() && !pointer.empty()) {
        size_t end = pointer.find('/', start);
        std::string token = pointer.substr(start, end == std::string::npos ? std::string::npos : end - start);
        std::string key;
        for (size_t i = 0; i < token.size(); ++i) {
            if (token[i] == '~' && i + 1 < token.size())
                key += token[++i] == '0' ? '~' : '/';
            else
                key += token[i];
        }
        size_t index = SIZE_MAX;
        const json* next = nullptr;
        if (node->is_object()) {
            size_t i = 0;
            for (auto it = node->begin(); it != node->end(); ++it, ++i)
                if (it.key() == key) {
                    index = i;
                    next = &*it;
                    break;
                }
        } else if (node->is_array()) {
            char* endp = nullptr;
            unsigned long long i = std::strtoull(key.c_str(), &endp, 10);
            if (!key.empty() && *endp == '\0' && i < node->size()) index = size_t(i), next = &(*node)[size_t(i)];
        }
        position.push_back(index);
        if (!next) break;
        node = next;
        if (end == std::string::npos) break;
        start = end + 1;
    }
    return position;
}

} // namespace

std::vector<Problem> inDocumentOrder(const json& doc, std::vector<Problem> problems) {
    std::vector<std::pair<std::vector<size_t>, Problem>> ordered;
    ordered.reserve(problems.size());
    for (Problem& problem : problems) ordered.emplace_back(documentPosition(doc, problem.pointer), std::move(problem));
    std::stable_sort(ordered.begin(), ordered.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    problems.clear();
    for (auto& [_, problem] : ordered) problems.push_back(std::move(problem));
    return problems;
}

} // namespace parsing

} // namespace trompe
