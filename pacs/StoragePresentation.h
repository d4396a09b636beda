#pragma once

#include <dcmtk/config/osconfig.h>
#include <dcmtk/ofstd/oflist.h>
#include <dcmtk/ofstd/ofstring.h>
#include <vector>

namespace fovea {

// The image storage SOP classes Fovea accepts when a peer sends it images
// (C-GET on our association, C-MOVE to our SCP): the volumes the loader
// reads, and the kinds a CT/MR study commonly carries beside them.
const std::vector<const char*>& storageSopClasses();

// Transfer syntaxes offered: explicit and implicit little endian always;
// for storage also the lossless compressed syntaxes the loader decodes, so
// a PACS need not decompress for us.
OFList<OFString> transferSyntaxes(bool storage);

// DCMTK's own log off: failures reach the user as one PacsError line, and a
// command's stdout carries its JSON only.
void silenceDcmtkLog();

} // namespace fovea
