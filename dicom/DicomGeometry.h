#pragma once

#include "Volume.h"

#include <string>
#include <vector>

namespace fovea {

// One output slice of a stack: either a frame read from a file, or (for a
// missing slice) a blend of the two nearest slices that were read.
struct StackSlice {
    int frame = -1;           // index into the frames given to computeStackGeometry; -1 = interpolated
    int below = -1, above = -1; // output slice indices blended when frame == -1
    double weight = 0.0;      // share of `above` in the blend
};

struct StackGeometry {
    Dims dims;
    Vec3 spacing{1, 1, 1};
    Vec3 origin;
    Mat3 direction;
    std::vector<StackSlice> slices; // one per output z index
    std::vector<std::string> warnings;
};

struct StackInput {
    std::vector<Vec3> positions; // ImagePositionPatient of every frame, in a stable order
    Vec3 rowDirection, columnDirection;
    double rowSpacing = 1, columnSpacing = 1, sliceThickness = 0;
    int rows = 0, columns = 0;
};

// Orders frames along the slice normal (row x column) and derives spacing
// from the positions. What is loaded when the stack is not regular:
// - duplicated positions: the first frame (in input order) at each position;
// - missing slices (gaps that are 2..MaxFilledGap whole spacings): the full
//   extent on the regular grid, each missing slice interpolated linearly from
//   its neighbours, so geometry stays true and nothing is dropped;
// - any other non-uniform spacing: the longest run of uniformly spaced slices;
// - gantry tilt: the slices as they are, along the normal (not de-sheared);
// - a single slice: one slice, z spacing = SliceThickness (else 1 mm).
// Every case adds a warning naming what was found and what was done.
StackGeometry computeStackGeometry(const StackInput& input);

inline constexpr int MaxFilledGap = 4;

} // namespace fovea
