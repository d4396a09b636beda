#pragma once

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>

namespace fovea {

// A failure talking to a PACS, in plain words for the user: refused,
// unreachable, timed out, or what the peer answered.
class PacsError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

// A DICOM application entity on the network: "AET@HOST:PORT".
struct PacsNode {
    std::string aeTitle;
    std::string host;
    uint16_t port = 104;
    friend bool operator==(const PacsNode&, const PacsNode&) = default;
};

// An AE title as PS3.5 allows it: 1 to 16 characters of the default
// repertoire, no backslash, no control characters, not all spaces.
bool validAeTitle(const std::string& title);

// Parses "AET@HOST:PORT"; none (and the reason in *error) when malformed.
std::optional<PacsNode> parsePacsNode(const std::string& text, std::string* error = nullptr);
std::string nodeName(const PacsNode& node); // back to "AET@HOST:PORT"

// Fovea's side of an association.
struct PacsSettings {
    std::string callingAeTitle = "FOVEA";
    int connectTimeoutSeconds = 10; // TCP connect and association negotiation
    int dimseTimeoutSeconds = 30;   // each message the peer owes us
    int maxFindAnswers = 10000;     // a C-FIND with more matches is stopped: narrow the query
};

} // namespace fovea
