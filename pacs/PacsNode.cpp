#include "PacsNode.h"

#include <algorithm>
#include <charconv>

namespace fovea {

bool validAeTitle(const std::string& title) {
    if (title.empty() || title.size() > 16)
        return false;
    const bool printable = std::all_of(title.begin(), title.end(), [](char c) {
        const auto u = static_cast<unsigned char>(c);
        return u >= 0x20 && u < 0x7f && c != '\\';
    });
    return printable && title.find_first_not_of(' ') != std::string::npos;
}

std::optional<PacsNode> parsePacsNode(const std::string& text, std::string* error) {
    auto fail = [error](const std::string& why) -> std::optional<PacsNode> {
        if (error)
            *error = why;
        return std::nullopt;
    };
    const size_t at = text.find('@');
    const size_t colon = text.rfind(':');
    if (at == std::string::npos || colon == std::string::npos || colon < at)
        return fail("a PACS node is AET@HOST:PORT, not '" + text + "'");
    PacsNode node;
    node.aeTitle = text.substr(0, at);
    node.host = text.substr(at + 1, colon - at - 1);
    const std::string port = text.substr(colon + 1);
    if (!validAeTitle(node.aeTitle))
        return fail("'" + node.aeTitle +
                    "' is no AE title (1 to 16 printable characters, no backslash)");
    // Printable, no space, no separator: DCMTK gets the whole name, nothing else.
    const bool printableHost = std::all_of(node.host.begin(), node.host.end(), [](char c) {
        const auto u = static_cast<unsigned char>(c);
        return u > 0x20 && u < 0x7f && c != '\\' && c != '/';
    });
    if (node.host.empty() || node.host.size() > 255 || !printableHost)
        return fail("'" + node.host + "' is no host name");
    unsigned value = 0;
    const auto [end, ec] = std::from_chars(port.data(), port.data() + port.size(), value);
    if (ec != std::errc() || end != port.data() + port.size() || value < 1 || value > 65535)
        return fail("'" + port + "' is no port (1 to 65535)");
    node.port = uint16_t(value);
    return node;
}

std::string nodeName(const PacsNode& node) {
    return node.aeTitle + "@" + node.host + ":" + std::to_string(node.port);
}

} // namespace fovea
