// The few immediate-mode GL helpers every figure uses: a frame in pixel
// coordinates (y down), colours, filled rectangles, and the thread's fonts.
#pragma once

#include "core/status.h"
#include "render/image.h"
#include "render/offscreen_context.h"
#include "render/text.h"

namespace lakewatch {

// Binds width x height, sets a pixel projection with y growing down, clears to `background`.
Status BeginPixelFrame(OffscreenContext& context, int width, int height, const Rgb& background);
void SetColour(const Rgb& c);
void FillRect(double x0, double y0, double x1, double y1);
// The thread's font of `size` pixels, loaded once into the thread's context.
Result<const Font*> FontForThisThread(int size);

}  // namespace lakewatch
