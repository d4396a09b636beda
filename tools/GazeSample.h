#pragma once

namespace fovea {

// One gaze point. t is in seconds since the source was opened (each source
// keeps its own monotonic clock); x and y are screen fractions, 0..1 from
// the top-left corner of the primary screen. An invalid sample (a blink,
// the tracker lost the eyes, the pointer off the screen) carries no usable
// position.
struct GazeSample {
    double t = 0;
    double x = 0.5;
    double y = 0.5;
    bool valid = false;
};

} // namespace fovea
