#pragma once

#include <string>

namespace fovea {

// What a file says it is, from its meta header alone (group 0002: no
// dataset parsed, so a hostile body cannot reach DCMTK's parser here):
// what a C-STORE or a STOW-RS sends it as.
struct FileKind {
    std::string sopClass, sopInstance, transferSyntax;
    std::string error; // why it cannot be sent, in plain words; empty when it can
};
// Stat'ed first: DCMTK's open of a FIFO would wait for a writer for ever.
FileKind kindOf(const std::string& path);

} // namespace fovea
