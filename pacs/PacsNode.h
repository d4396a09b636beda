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

// How Fovea signs in to a DICOMweb service and whom it trusts. The secrets
// stay in their files, read when a request is made: never in a node's
// name, the command line, the settings or a log.
struct WebAccess {
    std::string user;         // HTTP basic, with the password in passwordFile
    std::string passwordFile;
    std::string tokenFile;    // a bearer token (OAuth 2)
    std::string caFile;       // PEM: the authorities trusted for https; empty: the system's
    friend bool operator==(const WebAccess&, const WebAccess&) = default;
};

// A DICOM application entity on the network, "AET@HOST:PORT", or a
// DICOMweb service, "dicomweb+http://HOST:PORT/PATH" (or +https).
struct PacsNode {
    std::string aeTitle; // DIMSE only
    std::string host;
    uint16_t port = 104;
    bool web = false;    // DICOMweb: QIDO-RS, WADO-RS, STOW-RS over HTTP
    bool tls = false;    // https
    std::string path;    // the service's root, "/dicom-web"; no trailing slash
    WebAccess access;
    friend bool operator==(const PacsNode&, const PacsNode&) = default;
};

// An AE title as PS3.5 allows it: 1 to 16 characters of the default
// repertoire, no backslash, no control characters, not all spaces.
bool validAeTitle(const std::string& title);

// Parses "AET@HOST:PORT" or "dicomweb+http(s)://HOST[:PORT][/PATH]"; none
// (and the reason in *error) when malformed. User names and passwords in
// the URL are refused: they belong in WebAccess.
std::optional<PacsNode> parsePacsNode(const std::string& text, std::string* error = nullptr);
std::string nodeName(const PacsNode& node); // back to the text it was parsed from
// The node for messages: "'ORTHANC' at host:4242" or the DICOMweb URL.
std::string where(const PacsNode& node);

// Fovea's side of an association.
struct PacsSettings {
    std::string callingAeTitle = "FOVEA";
    int connectTimeoutSeconds = 10; // TCP connect and association negotiation
    int dimseTimeoutSeconds = 30;   // each message the peer owes us
    int maxFindAnswers = 10000;     // a C-FIND with more matches is stopped: narrow the query
    // What one retrieve may write (C-MOVE's receiver refuses images past it),
    // and the free space it leaves on the folder's disk.
    int64_t maxRetrieveBytes = int64_t(256) << 30;
    int64_t keepFreeBytes = int64_t(256) << 20;
};

} // namespace fovea
