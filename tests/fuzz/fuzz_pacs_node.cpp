// parsePacsNode, the door every PACS node passes (the command line, the
// settings page, QSettings), on arbitrary bytes: it returns, and what it
// accepts is a valid AE title (or a DICOMweb URL with no user in it), a
// printable host without separators and a port, and prints back to a
// string it parses again to the same node.
#include "FuzzRequire.h"
#include "PacsNode.h"

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

using namespace fovea;
using fuzz::require;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    std::string error;
    const auto node = parsePacsNode(text, &error);
    if (!node) {
        require(!error.empty());
        return 0;
    }
    require(node->web ? node->aeTitle.empty() : validAeTitle(node->aeTitle));
    require(node->web || (!node->tls && node->path.empty()));
    require(node->path.empty() || (node->path.front() == '/' && node->path.back() != '/'));
    require(!node->host.empty());
    for (const char c : node->host) // printable, no space or separator
        require(static_cast<unsigned char>(c) > 0x20 && static_cast<unsigned char>(c) < 0x7f &&
                c != '\\' && c != '/' && c != '@');
    require(node->port >= 1);
    const auto again = parsePacsNode(nodeName(*node));
    require(again && *again == *node);
    return 0;
}
