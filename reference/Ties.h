// Ties: a discrete choice (nearest texel, toon band, spot cone edge, box face, coplanar surfaces)
// whose deciding quantity lies within the Conformance rule's 10⁻⁵ of its tie, so that either side
// conforms. Set anywhere during one pixel's evaluations and read by the output stage.
#pragma once

#include <cmath>

namespace trompe::reference {

// Reset before a pixel's evaluations, read after them (Output.cpp); one per rendering thread.
extern constinit thread_local bool tieSeen;

constexpr double tieTolerance = 1e-5;

inline void noteTie(double quantity, double threshold, double tolerance = tieTolerance) {
    if (std::fabs(quantity - threshold) <= tolerance) tieSeen = true;
}

} // namespace trompe::reference
