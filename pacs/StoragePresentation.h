#pragma once

#include <dcmtk/config/osconfig.h>
#include <dcmtk/ofstd/oflist.h>
#include <dcmtk/ofstd/ofstring.h>
#include <string>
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

// Whether a peer's SOP Instance UID may name a file: a UID's characters
// (digits and dots), 1 to 64 of them. Nothing else from the network becomes
// a path.
bool isFileSafeUid(const std::string& uid);

// ".dcm.<pid>.part": what an image being received is called until it is
// whole; the pid lets the next start tell a killed retrieve's parts from a
// live one's (removeStalePartFilesIn), and the loader never reads them.
std::string partSuffix();

// Once per process, before the first association: DCMTK's own log off
// (failures reach the user as one PacsError line, and a command's stdout
// carries its JSON only), and Nagle's algorithm off on DCMTK's sockets
// (TCP_NODELAY=1 in the environment, unless the user set it): with it on,
// every image of a retrieve waited for a delayed ACK, 89 ms per image on
// loopback (5.7 s against 42 ms for 64 small images, bench_pacs).
void prepareDcmtkNetwork();

} // namespace fovea
