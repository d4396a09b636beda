#include "PacsNode.h"

#include <algorithm>
#include <charconv>
#include <string_view>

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

namespace {

// Printable, no space, no separator: DCMTK and the URL get the whole name, nothing else.
bool validHost(const std::string& host) {
    const bool printable = std::all_of(host.begin(), host.end(), [](char c) {
        const auto u = static_cast<unsigned char>(c);
        return u > 0x20 && u < 0x7f && c != '\\' && c != '/' && c != '@' && c != '?' && c != '#';
    });
    return !host.empty() && host.size() <= 255 && printable;
}

std::optional<uint16_t> portOf(const std::string& text) {
    unsigned value = 0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (ec != std::errc() || end != text.data() + text.size() || value < 1 || value > 65535)
        return std::nullopt;
    return uint16_t(value);
}

constexpr std::string_view WebPlain = "dicomweb+http://", WebTls = "dicomweb+https://";

std::optional<PacsNode> parseWebNode(const std::string& text, std::string* error) {
    auto fail = [error](const std::string& why) -> std::optional<PacsNode> {
        if (error)
            *error = why;
        return std::nullopt;
    };
    PacsNode node;
    node.web = true;
    node.tls = text.starts_with(WebTls);
    const std::string rest = text.substr(node.tls ? WebTls.size() : WebPlain.size());
    const size_t slash = rest.find('/');
    const std::string authority = rest.substr(0, slash);
    node.path = slash == std::string::npos ? std::string() : rest.substr(slash);
    while (!node.path.empty() && node.path.back() == '/')
        node.path.pop_back();
    if (authority.find('@') != std::string::npos)
        return fail("a DICOMweb node's URL holds no user or password (give --user and "
                    "--password-file, or --token-file)");
    const bool printablePath = std::all_of(node.path.begin(), node.path.end(), [](char c) {
        const auto u = static_cast<unsigned char>(c);
        return u > 0x20 && u < 0x7f && c != '\\' && c != '?' && c != '#' && c != '%';
    });
    if (!printablePath || node.path.size() > 1024)
        return fail("'" + node.path + "' is no DICOMweb path");
    const size_t colon = authority.rfind(':');
    node.host = authority.substr(0, colon);
    node.port = node.tls ? 443 : 80;
    if (colon != std::string::npos) {
        const std::string portText = authority.substr(colon + 1);
        const auto port = portOf(portText);
        if (!port)
            return fail("'" + portText + "' is no port (1 to 65535)");
        node.port = *port;
    }
    if (!validHost(node.host))
        return fail("'" + node.host + "' is no host name");
    return node;
}

} // namespace

std::optional<PacsNode> parsePacsNode(const std::string& text, std::string* error) {
    auto fail = [error](const std::string& why) -> std::optional<PacsNode> {
        if (error)
            *error = why;
        return std::nullopt;
    };
    if (text.starts_with(WebPlain) || text.starts_with(WebTls))
        return parseWebNode(text, error);
    const size_t at = text.find('@');
    const size_t colon = text.rfind(':');
    if (at == std::string::npos || colon == std::string::npos || colon < at)
        return fail("a PACS node is AET@HOST:PORT or dicomweb+http(s)://HOST:PORT/PATH, not '" +
                    text + "'");
    PacsNode node;
    node.aeTitle = text.substr(0, at);
    node.host = text.substr(at + 1, colon - at - 1);
    const std::string port = text.substr(colon + 1);
    if (!validAeTitle(node.aeTitle))
        return fail("'" + node.aeTitle +
                    "' is no AE title (1 to 16 printable characters, no backslash)");
    if (!validHost(node.host))
        return fail("'" + node.host + "' is no host name");
    const auto value = portOf(port);
    if (!value)
        return fail("'" + port + "' is no port (1 to 65535)");
    node.port = *value;
    return node;
}

std::string nodeName(const PacsNode& node) {
    if (node.web)
        return std::string(node.tls ? WebTls : WebPlain) + node.host + ":" +
               std::to_string(node.port) + node.path;
    return node.aeTitle + "@" + node.host + ":" + std::to_string(node.port);
}

std::string where(const PacsNode& node) {
    if (node.web)
        return nodeName(node);
    return "'" + node.aeTitle + "' at " + node.host + ":" + std::to_string(node.port);
}

} // namespace fovea
