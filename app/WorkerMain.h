// `trompe worker --fd N`, once main.cpp has read its flags: one render process, one EGL context.
#pragma once

#include "server/RenderJob.h"

namespace trompe {

// A render worker on the Unix socket `fd` (started by serve); cacheBytes < 0: the default budget.
int runWorker(int fd, const JobLimits& limits, long cacheBytes);

} // namespace trompe
