#include "MultipartReader.h"

#include <algorithm>
#include <cctype>

namespace fovea {
namespace {

std::string lower(std::string_view text) {
    std::string out(text);
    std::transform(out.begin(), out.end(), out.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
    return out;
}

std::string_view trimmed(std::string_view text) {
    while (!text.empty() && (text.front() == ' ' || text.front() == '\t'))
        text.remove_prefix(1);
    while (!text.empty() && (text.back() == ' ' || text.back() == '\t'))
        text.remove_suffix(1);
    return text;
}

// RFC 2046's bchars, loosely: printable, spaces inside but not last.
bool validBoundary(std::string_view b) {
    return !b.empty() && b.size() <= 70 && b.back() != ' ' &&
           std::all_of(b.begin(), b.end(),
                       [](unsigned char c) { return c >= 0x20 && c < 0x7f && c != '"'; });
}

} // namespace

std::optional<std::string> multipartBoundary(std::string_view contentType) {
    if (!lower(trimmed(contentType.substr(0, contentType.find(';')))).starts_with("multipart/"))
        return std::nullopt;
    size_t at = contentType.find(';');
    while (at != std::string_view::npos) {
        const size_t next = contentType.find(';', at + 1);
        std::string_view parameter = trimmed(contentType.substr(at + 1, next - at - 1));
        at = next;
        const size_t equals = parameter.find('=');
        if (equals == std::string_view::npos ||
            lower(trimmed(parameter.substr(0, equals))) != "boundary")
            continue;
        std::string_view value = trimmed(parameter.substr(equals + 1));
        if (value.size() >= 2 && value.front() == '"' && value.back() == '"')
            value = value.substr(1, value.size() - 2);
        if (!validBoundary(value))
            return std::nullopt;
        return std::string(value);
    }
    return std::nullopt;
}

MultipartReader::MultipartReader(std::string boundary, Handler handler, uint64_t maxPartBytes)
    : m_delimiter("\r\n--" + std::move(boundary)), m_handler(std::move(handler)),
      m_maxPartBytes(maxPartBytes) {
    m_buffer = "\r\n"; // the first delimiter may open the body: it is then preceded by nothing
}

bool MultipartReader::fail(std::string why) {
    m_state = State::Failed;
    m_error = std::move(why);
    m_buffer.clear();
    m_pos = 0;
    return false;
}

bool MultipartReader::feed(std::string_view bytes) {
    if (m_state == State::Failed)
        return false;
    if (m_state == State::Done)
        return true;
    m_buffer.append(bytes);
    while (step()) {
    }
    m_buffer.erase(0, m_pos); // once a feed: what is left is a delimiter's tail or a header block
    m_pos = 0;
    return m_state != State::Failed;
}

bool MultipartReader::parseHeaders(std::string_view block) {
    std::map<std::string, std::string> headers;
    while (!block.empty()) {
        const size_t eol = block.find("\r\n");
        const std::string_view line = block.substr(0, eol);
        block = eol == std::string_view::npos ? std::string_view() : block.substr(eol + 2);
        if (line.empty())
            continue;
        const size_t colon = line.find(':');
        if (colon == std::string_view::npos || colon == 0)
            return fail("a part's header line has no name: '" + std::string(line.substr(0, 80)) +
                        "'");
        headers[lower(trimmed(line.substr(0, colon)))] =
            std::string(trimmed(line.substr(colon + 1)));
    }
    ++m_parts;
    m_partBytes = 0;
    if (m_handler.begin)
        m_handler.begin(headers);
    return true;
}

// One transition, consuming what it can (m_pos moves; feed compacts the
// buffer once); false when it needs more bytes (or the body has ended or
// failed).
bool MultipartReader::step() {
    const std::string_view buf = std::string_view(m_buffer).substr(m_pos);
    switch (m_state) {
    case State::Preamble: {
        const size_t at = buf.find(m_delimiter);
        if (at == std::string_view::npos) { // the preamble is ignored: keep only a delimiter's tail
            if (buf.size() >= m_delimiter.size())
                m_pos += buf.size() - m_delimiter.size() + 1;
            return false;
        }
        m_pos += at + m_delimiter.size();
        m_state = State::AfterDelimiter;
        return true;
    }
    case State::AfterDelimiter: {
        size_t pad = 0; // transport padding: spaces and tabs before the line's end
        while (pad < buf.size() && (buf[pad] == ' ' || buf[pad] == '\t'))
            ++pad;
        if (pad > 1024)
            return fail("a delimiter line is padded past 1 KiB");
        if (buf.size() < pad + 2)
            return false;
        if (buf.substr(pad, 2) == "--") {
            m_state = State::Done;
            m_buffer.clear();
            m_pos = 0;
            return false;
        }
        if (buf.substr(pad, 2) != "\r\n")
            return fail("a delimiter is followed by neither a line's end nor '--'");
        m_pos += pad + 2;
        m_state = State::Headers;
        return true;
    }
    case State::Headers: {
        if (buf.starts_with("\r\n")) { // a part without headers
            m_pos += 2;
            m_state = State::Body;
            return parseHeaders({});
        }
        const size_t end = buf.find("\r\n\r\n");
        if (end == std::string_view::npos) {
            if (buf.size() > MaxHeaderBytes)
                return fail("a part's headers are longer than 16 KiB");
            return false;
        }
        if (end > MaxHeaderBytes)
            return fail("a part's headers are longer than 16 KiB");
        const std::string block(buf.substr(0, end));
        m_pos += end + 4;
        m_state = State::Body;
        return parseHeaders(block);
    }
    case State::Body: {
        const size_t at = buf.find(m_delimiter);
        const size_t take = at != std::string_view::npos ? at
                            : buf.size() >= m_delimiter.size() ? buf.size() - m_delimiter.size() + 1
                                                               : 0;
        if (take > 0) {
            m_partBytes += take;
            if (m_partBytes > m_maxPartBytes)
                return fail("a part is larger than " + std::to_string(m_maxPartBytes) + " bytes");
            if (m_handler.data)
                m_handler.data(buf.substr(0, take));
            m_pos += take;
        }
        if (at == std::string_view::npos)
            return false;
        m_pos += m_delimiter.size();
        if (m_handler.end)
            m_handler.end();
        m_state = State::AfterDelimiter;
        return true;
    }
    case State::Done:
    case State::Failed:
        return false;
    }
    return false;
}

} // namespace fovea
