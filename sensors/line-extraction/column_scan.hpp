// The exact whole-column scan: the reference the fast path falls back on where a window around the
// brightest pixel cannot decide (a second peak as bright, a stripe too wide for the window, a hot
// pixel with a dimmer stripe elsewhere, an image too short for the window).
#pragma once

#include "line_extraction.hpp"

namespace seamtrack::sensors {

// The stripe of column `u`, background and noise from the whole column; false when it has none.
bool scan_column(const LineExtractionOptions& options, const ImageView& image, int u,
                 ProfilePoint& out);

}  // namespace seamtrack::sensors
