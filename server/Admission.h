// Admission by cost: before a worker allocates anything for a scene, its peak memory is estimated
// from what the scene asks for (framebuffers, triangles after tessellation, texels with their
// mips, inline arrays) and checked against the worker's budget. Over budget is a 422 naming the
// biggest contributor by pointer, never an out-of-memory kill or a 30 s timeout.
#pragma once

#include "protocol/SceneParser.h"

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace trompe {

// Bytes of peak worker memory per unit, measured with /usr/bin/time -f %M on `trompe render` over
// an empty scene's baseline (bench/admission-calibration.sh). Estimates, on the high side.
struct CostModel {
    static constexpr double perTriangle = 90;        // 4M- and 16M-triangle spheres: 86 B
    static constexpr double perProceduralTexel = 24; // checker 4096², linear: 22 B
    static constexpr double perEncodedTexel = 16;    // image and texels sources: RGBA8 + GL copy + decode
    static constexpr double mipFactor = 1.2;         // trilinear: checker 4096² 25.7 B against 22 B
    static constexpr double perPixelBase = 8;        // resolve, readback, PNG rows
    static constexpr double perSample8Bit = 9;       // 8192×2048 at 1 and 4 samples: 12 and 39.5 B/pixel
    static constexpr double perPixelOutline = 24;    // toon's id pass: 4096² ×4 toon 63 B against 40 B
    static constexpr double perInlineVertexByte = 2; // the Scene's arrays and the GPU copy
    // Format 1.1: the normal buffer's pass (RGBA32F on the GPU, read back and flipped), and every
    // image of every view held until the answer is sent (the raw samples, their PNG, its base64).
    static constexpr double perPixelNormalPass = 48; // format 1.2's uv buffer's pass too: 8192×2048 uv 778 MB, normal 784 MB
    // Format 1.2's bit_depth 16: RGBA16 samples and 16-bit rows; 8192×2048 at 1 and 4 samples
    // take 11.7 and 27.4 B/pixel more than at 8 bits.
    static constexpr double perSample16BitExtra = 6;
    static constexpr double perPixel16BitExtra = 7;
    // ...whose procedural and sRGB textures are RGBA32F on the GPU (renderer/gl/TextureUpload.cpp),
    // sRGB ones decoded through a float copy first: an estimate from those sizes, not measured.
    static constexpr double perDeepTexelExtra = 24;
    // Format 1.2's composited frames (a visible blend object): RGBA32F samples in place of 4-byte
    // ones and a resolved target beside them: an estimate from those sizes, not measured.
    static constexpr double perCompositedSampleExtra = 12;
    static constexpr double perPixelCompositedExtra = 8;
    static constexpr double perImageSampleByte = 3;
    // Format 1.2's instances: the scene's matrix (128 B), the frame's planned instance (~360 B) and
    // its GPU attributes (100 B), each view's copy of the last two: an estimate from those sizes.
    static constexpr double perInstance = 600;
    // Format 1.2's shadows: per casting triangle of every casting object, the BVH (48 B of
    // triangle, ~16 B of nodes), its build's scratch (76 B) and the GPU's copy (64 B).
    static constexpr double perShadowTriangle = 220;
    // ...and per shadowed light its cells (renderer/ShadowCells.h): six faces of headers, 128 to 512
    // a side by the triangles (shadowCellSize), 16 B each, and entries, a few per triangle, at most
    // 4 Mi of 16 B; all lights' cells at most 256 MiB (renderer/gl/Shadows.cpp).
    static constexpr double perCellEntry = 16;
    static constexpr double cellEntriesPerTriangle = 4;
    static constexpr double maxCellEntries = 4 << 20;
    static constexpr double maxCellBytes = 256 << 20;
};

struct CostItem {
    std::string pointer; // what the bytes are for
    double bytes = 0;
};

struct SceneCost {
    double total = 0;
    std::vector<CostItem> items; // biggest first
};

// The estimate for the scene as parsed; mesh files count once they are imported (call again).
SceneCost estimateCost(const Scene& scene);

// nullopt when the scene fits `budgetBytes`; else the problem (the biggest contributor's pointer,
// the estimate and the budget).
std::optional<Problem> admit(const Scene& scene, size_t budgetBytes);

// "768 MiB", "1.5 GiB", "12.3 MB"
std::string formatBytes(double bytes);

} // namespace trompe
