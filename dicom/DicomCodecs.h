#pragma once

namespace fovea {

// Registers DCMTK's JPEG (baseline, extended, lossless), JPEG-LS and RLE
// decoders exactly once per process; safe to call from any thread.
void registerDicomDecoders();

// Silences DCMTK's own log (once): the loader reports every problem itself as
// one line naming the file, and `fovea info` must keep stderr to that line.
void quietDicomLogging();

// The matching encoders, used only by the test-data writer.
void registerDicomEncoders();

} // namespace fovea
