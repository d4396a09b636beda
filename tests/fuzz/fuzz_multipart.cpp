// MultipartReader, the door a WADO-RS answer passes, on arbitrary bytes:
// the first line is the Content-Type header (its boundary), the rest the
// body. It returns, holds no more than a header block and a delimiter, and
// reads the same parts whatever the chunks the network cuts it into: fed
// whole and fed in pieces of a length the input picks, the parts, their
// headers and bytes, and the outcome are the same.
#include "FuzzRequire.h"
#include "MultipartReader.h"

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

using namespace fovea;
using fuzz::require;

namespace {

struct Seen {
    std::vector<std::string> events; // "B<headers>", "D<bytes>" merged per part, "E"
    bool ok = true, done = false;
    friend bool operator==(const Seen&, const Seen&) = default;
};

Seen readIn(const std::string& boundary, const std::string& body, size_t piece) {
    Seen seen;
    std::string data;
    MultipartReader::Handler handler{[&](const std::map<std::string, std::string>& headers) {
                                         std::string h = "B";
                                         for (const auto& [k, v] : headers)
                                             h += k + "=" + v + "\n";
                                         seen.events.push_back(h);
                                         data.clear();
                                     },
                                     [&](std::string_view bytes) { data.append(bytes); },
                                     [&] {
                                         seen.events.push_back("D" + data);
                                         seen.events.push_back("E");
                                     }};
    MultipartReader reader(boundary, handler, 1 << 20);
    for (size_t at = 0; at < body.size() && seen.ok; at += piece)
        seen.ok = reader.feed(std::string_view(body).substr(at, piece));
    seen.done = reader.done();
    require(seen.ok == reader.error().empty());
    return seen;
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string input(reinterpret_cast<const char*>(data), size);
    const size_t eol = input.find('\n');
    if (eol == std::string::npos)
        return 0;
    const auto boundary = multipartBoundary(input.substr(0, eol));
    if (!boundary)
        return 0;
    require(!boundary->empty() && boundary->size() <= 70);
    const std::string body = input.substr(eol + 1);
    const Seen whole = readIn(*boundary, body, body.size() + 1);
    const size_t piece = 1 + (size > 0 ? data[0] % 7 : 0);
    require(readIn(*boundary, body, piece) == whole);
    size_t bytes = 0;
    for (const std::string& e : whole.events)
        if (e.front() == 'D')
            bytes += e.size() - 1;
    require(bytes <= body.size());
    return 0;
}
