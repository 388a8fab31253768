// The resolve pass (MSAA resolve, readback, conversion to the output's channels (ColorConversion.h),
// top row first) and the outline pass (toon outlines painted over it).
#pragma once

#include "Frame.h"
#include "IdPass.h"
#include "ProgramCache.h"
#include "assets/Image.h"

#include <vector>

namespace trompe::gl {

struct ViewState;

// The view's colour (ViewState::color), resolved within ViewState::resolved, when colour is asked for.
void resolvePass(ViewState& view);
// Outlines painted over ViewState::color where ViewState::outlines; flips the ids top row first.
void outlinePass(ViewState& view);

// The frame's colour, resolved (a blit, or resolve.frag where Frame::shaderResolve) within
// `drawn` (FramePlan::drawn: outside it the background), read and converted to the output's
// channels. The image's pixels are written into `storage` (RenderTargets::takePixels: the last
// frame's, already faulted in), every byte of it: it may hold the last frame's.
Image readColor(const Frame& frame, const PixelRect& drawn, ProgramCache& programs, std::vector<uint8_t> storage = {});

// Outlines (Outline.h) replace the colour, covered (alpha 1), in the output colour space.
// `outlineWidthOf[k]` is the outline width of the plan's object k − 1 (0: none).
void paintOutlines(const Scene& scene, const FramePlan& plan, const PixelIds& ids, const std::vector<int>& outlineWidthOf, Image& image);

} // namespace trompe::gl
