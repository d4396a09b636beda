#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>

namespace fovea {

// The boundary of a "multipart/related; type=...; boundary=..." content
// type (RFC 2046: 1 to 70 characters, quoted or not); none when it has
// none or is not multipart.
std::optional<std::string> multipartBoundary(std::string_view contentType);

// A multipart body (RFC 2046) read as it arrives, in chunks of any size: a
// WADO-RS response is a series, streamed to disk one part at a time, so
// nothing holds more than one header block and a delimiter's length.
// Hostile input ends in error(), never in unbounded memory: a part's
// headers are at most MaxHeaderBytes, a part's body at most maxPartBytes.
class MultipartReader {
  public:
    static constexpr size_t MaxHeaderBytes = 16 * 1024;

    struct Handler {
        // A part begins; its header names are lower case.
        std::function<void(const std::map<std::string, std::string>& headers)> begin;
        std::function<void(std::string_view bytes)> data;
        std::function<void()> end; // the part's body is whole
    };

    MultipartReader(std::string boundary, Handler handler, uint64_t maxPartBytes);

    // Feeds the next bytes; false once the body is malformed (error() says
    // how). Bytes after the closing delimiter are ignored.
    bool feed(std::string_view bytes);
    // Whether the closing delimiter was read: a body cut short is not done.
    bool done() const { return m_state == State::Done; }
    const std::string& error() const { return m_error; }
    int parts() const { return m_parts; }

  private:
    enum class State { Preamble, AfterDelimiter, Headers, Body, Done, Failed };
    bool step();
    bool fail(std::string why);
    bool parseHeaders(std::string_view block);

    std::string m_delimiter; // CRLF "--" boundary
    Handler m_handler;
    uint64_t m_maxPartBytes;
    State m_state = State::Preamble;
    std::string m_buffer; // bytes not yet consumed, from m_pos on
    size_t m_pos = 0;
    uint64_t m_partBytes = 0;
    int m_parts = 0;
    std::string m_error;
};

} // namespace fovea
