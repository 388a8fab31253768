// Stage 4, output: the format's quantisation of each pixel's centre, the Conformance rule's range
// over the points `jitter` from it, the per-pixel buffers, toon outlines and the 1.1 buffer images.
#pragma once

#include "ReferenceRenderer.h"
#include "Tracer.h"

#include "protocol/Resolve.h"

#include <vector>

namespace trompe::reference {

// Every pixel of the image through `tracer`: colours, buffers, ranges and ties. Sets
// uncertainCover where another surface (or none) lies within the jitter of a pixel's centre.
Result renderPixels(const Scene& scene, const Tracer& tracer, const Options& options, std::vector<bool>& uncertainCover);

// The toon outlines over a rendered image (Outlines.cpp).
void paintOutlines(const Scene& scene, const ResolvedScene& resolved, Result& r, const std::vector<bool>& uncertainCover);

} // namespace trompe::reference
