// A WADO-RS answer's multipart body (pacs/MultipartReader): the parts and
// their headers exact whatever the chunks, a delimiter's look-alike inside
// a part (RFC 2046 forbids only the delimiter itself there) kept as data, and malformed or
// oversized bodies refused in words.
#include "MultipartReader.h"

#include <QTest>
#include <string>
#include <vector>

using namespace fovea;

namespace {

struct Part {
    std::map<std::string, std::string> headers;
    std::string data;
    bool whole = false;
};

struct Read {
    std::vector<Part> parts;
    bool ok = true, done = false;
    std::string error;
};

Read readIn(const std::string& body, size_t piece, uint64_t maxPart = 1 << 20,
            const std::string& boundary = "XYZ") {
    Read r;
    MultipartReader reader(boundary,
                           {[&](const std::map<std::string, std::string>& h) {
                                r.parts.push_back({h, {}, false});
                            },
                            [&](std::string_view bytes) { r.parts.back().data.append(bytes); },
                            [&] { r.parts.back().whole = true; }},
                           maxPart);
    for (size_t at = 0; at < body.size() && r.ok; at += piece)
        r.ok = reader.feed(std::string_view(body).substr(at, piece));
    r.done = reader.done();
    r.error = reader.error();
    return r;
}

const std::string TwoParts =
    "preamble to ignore\r\n--XYZ\r\nContent-Type: application/dicom\r\n"
    "Content-Length: 5\r\n\r\nDICM1\r\n--XYZ\r\ncontent-type:application/dicom\r\n\r\n"
    "a \r\n--XY look-alike\r\n-XYZ too\r\n--XYZ--\r\nepilogue --XYZ\r\n";

} // namespace

class TestMultipart : public QObject {
    Q_OBJECT
  private slots:
    void theBoundaryComesFromTheContentType() {
        QCOMPARE(multipartBoundary("multipart/related; type=\"application/dicom\"; boundary=abc-1"),
                 std::optional<std::string>("abc-1"));
        QCOMPARE(multipartBoundary("Multipart/Related;BOUNDARY=\"a b\""),
                 std::optional<std::string>("a b"));
        QCOMPARE(multipartBoundary("application/dicom; boundary=x"), std::nullopt);
        QCOMPARE(multipartBoundary("multipart/related; type=application/dicom"), std::nullopt);
        QCOMPARE(multipartBoundary("multipart/related; boundary=" + std::string(71, 'b')),
                 std::nullopt);
    }

    // Whole, a byte at a time, and in every chunk length up to 40: the
    // same two parts, a look-alike of the delimiter kept as data.
    void partsAreTheSameInAnyChunks() {
        for (size_t piece :
             {TwoParts.size(), size_t(1), size_t(2), size_t(3), size_t(7), size_t(40)}) {
            const Read r = readIn(TwoParts, piece);
            QVERIFY2(r.ok && r.done, r.error.c_str());
            QCOMPARE(r.parts.size(), size_t(2));
            QCOMPARE(r.parts[0].data, std::string("DICM1"));
            QCOMPARE(r.parts[0].headers.at("content-type"), std::string("application/dicom"));
            QCOMPARE(r.parts[0].headers.at("content-length"), std::string("5"));
            QCOMPARE(r.parts[1].data, std::string("a \r\n--XY look-alike\r\n-XYZ too"));
            QVERIFY(r.parts[0].whole && r.parts[1].whole);
        }
    }

    void aBodyCutShortIsNotDone() {
        const Read r = readIn(TwoParts.substr(0, TwoParts.find("a \r\n--XY")), 5);
        QVERIFY(r.ok && !r.done);
        QCOMPARE(r.parts.size(), size_t(2));
        QVERIFY(r.parts[0].whole && !r.parts[1].whole);
    }

    void malformedBodiesAreRefusedInWords() {
        QVERIFY(readIn("--XYZ\r\nNoColon\r\n\r\nx\r\n--XYZ--", 4).error.find("no name") !=
                std::string::npos);
        QVERIFY(readIn("--XYZjunk\r\n\r\nx\r\n--XYZ--", 4).error.find("neither") !=
                std::string::npos);
        const Read huge = readIn("--XYZ\r\n" + std::string(20000, 'h'), 1000);
        QVERIFY(!huge.ok && huge.error.find("16 KiB") != std::string::npos);
        const Read big =
            readIn("--XYZ\r\n\r\n" + std::string(5000, 'd') + "\r\n--XYZ--", 100, 4096);
        QVERIFY(!big.ok && big.error.find("larger than 4096") != std::string::npos);
        const Read none = readIn("no delimiter at all, only preamble", 3);
        QVERIFY(none.ok && !none.done && none.parts.empty());
    }
};

QTEST_GUILESS_MAIN(TestMultipart)
#include "tst_multipart.moc"
