// What one view's passes share: the frame and the view's plan they read, and what each pass leaves
// for the next. The passes, in the order GlRenderer runs them:
//   opaquePass (ScenePass.h)   the scene's objects into the colour target, and with one sample the
//                              pixel ids beside the colour
//   idsPass (IdPass.h)         the pixel ids (view depth, object, normal): read from the opaque
//                              pass's attachments, or drawn by the object-depth pass
//   resolvePass (Readback.h)   the MSAA resolve and the readback of the colour, in the output's channels
//   outlinePass (Readback.h)   toon outlines painted over the read colour, from the ids
// Format 1.2's shadows need no pass: the opaque pass casts its rays itself, from the BVH and cells
// that prepareShadows (Shadows.h) built once for every view. Its blend pass will slot in after
// idsPass and before resolvePass (transparent objects over the opaque colour, depth-tested against
// it and not written to the ids, which say what is opaque).
#pragma once

#include "Frame.h"
#include "IdPass.h"
#include "ProgramCache.h"
#include "assets/Image.h"

#include <vector>

namespace trompe::gl {

struct ViewState {
    const Frame& frame;
    const FramePlan& plan;
    ProgramCache& programs;
    RenderTargets& targets;
    PixelRect resolved; // what resolvePass reads: FramePlan::drawn, or the whole frame

    // What the view asks of its passes, decided before them (GlRenderer.cpp).
    bool idsWanted = false;          // toon outlines or extra buffers: the single-sample ids of every pixel
    bool normals = false;            // ...with the normal buffer
    bool uv = false;                 // ...with format 1.2's uv buffer (drawn by the object-depth pass)
    bool idsInColorPass = false;     // one sample, colour drawn: the opaque pass writes the ids itself
    std::vector<int> outlineWidthOf; // per plan object k, at k + 1 (0: none): paintOutlines's
    bool outlines = false;           // any outline width above 0
    Buffer instances;                // format 1.2: the plan's instance transforms (uploadInstances), where an object has several

    // What the passes leave.
    PixelIds ids; // idsPass's, where idsWanted
    Image color;  // resolvePass's, where colour is asked for; outlinePass paints over it
};

} // namespace trompe::gl
