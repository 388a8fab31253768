// The opaque pass (the colour pass): clear, depth state, one draw per visible object with its
// program and uniforms; and format 1.2's blend pass after it.
#pragma once

#include "Frame.h"
#include "ProgramCache.h"

namespace trompe::gl {

struct ViewState;

// The view's objects into the colour target, when colour is asked for; with
// ViewState::idsInColorPass, the pixel ids beside the colour (idsPass reads them).
void opaquePass(ViewState& view);

// With `extras`, the pass also writes the pixel ids (view depth, object, and the normal with
// `extraNormals`) into the single-sample pass's attachments (single-sample frames only).
// `instances`: the plan's uploadInstances (MeshUpload.h), whose runs are drawn by one call each; 0: every instance by a call of its own.
void drawColor(const Frame& frame, const FramePlan& plan, ProgramCache& programs, IdTarget* extras = nullptr, bool extraNormals = false, GLuint instances = 0);

// Format 1.2's blend pass: the view's blend objects over the opaque colour, farthest first, each
// one's back faces then its front faces, depth-tested against the opaque surfaces and composited
// premultiplied (Frame::composited; the composite pass resolves).
void blendPass(ViewState& view);

// A mapping's uniforms (scale, offset, centre and sizes; mapping.glsl) for an object of `mesh`.
void setUvMapping(const ShaderProgram& p, const UvMapping& mapping, const MeshData& mesh);

} // namespace trompe::gl
