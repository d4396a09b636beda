#pragma once
// Builds DICOM files byte by byte (explicit VR little endian), so the bad-input
// tests control every length and value, including wrong ones.
#include <QByteArray>
#include <QFile>
#include <QString>

#include <cstdint>
#include <string>

namespace fovea::test {

class DicomBytes {
  public:
    static bool hasLongLength(const char* vr) {
        const std::string v(vr);
        return v == "OB" || v == "OW" || v == "SQ" || v == "UN" || v == "UT" || v == "OF";
    }

    // Tag, VR and a declared length that may disagree with what follows.
    DicomBytes& header(uint16_t group, uint16_t element, const char* vr, uint32_t length) {
        u16(group);
        u16(element);
        m_bytes.append(vr, 2);
        if (hasLongLength(vr)) {
            u16(0);
            u32(length);
        } else {
            u16(uint16_t(length));
        }
        return *this;
    }
    DicomBytes& raw(const QByteArray& value) {
        m_bytes.append(value);
        return *this;
    }
    DicomBytes& element(uint16_t group, uint16_t element, const char* vr, QByteArray value) {
        if (value.size() % 2)
            value.append(std::string(vr) == "UI" || std::string(vr) == "OB" ? '\0' : ' ');
        header(group, element, vr, uint32_t(value.size()));
        return raw(value);
    }
    DicomBytes& str(uint16_t group, uint16_t element, const char* vr, const char* value) {
        return this->element(group, element, vr, QByteArray(value));
    }
    DicomBytes& us(uint16_t group, uint16_t element, uint16_t value) {
        QByteArray b;
        b.append(char(value & 0xff)).append(char(value >> 8));
        return this->element(group, element, "US", b);
    }

    // Preamble, "DICM" and a file meta group naming the transfer syntax.
    static DicomBytes fileStart(const char* sopClass = "1.2.840.10008.5.1.4.1.1.2",
                                const char* transferSyntax = "1.2.840.10008.1.2.1") {
        DicomBytes meta;
        meta.element(0x0002, 0x0001, "OB", QByteArray("\0\1", 2));
        meta.str(0x0002, 0x0002, "UI", sopClass);
        meta.str(0x0002, 0x0003, "UI", "1.2.826.0.1.3680043.9.9999.1");
        meta.str(0x0002, 0x0010, "UI", transferSyntax);
        DicomBytes file;
        file.m_bytes = QByteArray(128, '\0') + "DICM";
        QByteArray length(4, '\0');
        const auto n = uint32_t(meta.m_bytes.size());
        for (int i = 0; i < 4; ++i)
            length[i] = char((n >> (8 * i)) & 0xff);
        file.element(0x0002, 0x0000, "UL", length);
        file.m_bytes.append(meta.m_bytes);
        return file;
    }

    const QByteArray& bytes() const { return m_bytes; }

    bool save(const QString& path) const {
        QFile f(path);
        return f.open(QIODevice::WriteOnly) && f.write(m_bytes) == m_bytes.size();
    }

  private:
    void u16(uint16_t v) { m_bytes.append(char(v & 0xff)).append(char(v >> 8)); }
    void u32(uint32_t v) {
        for (int i = 0; i < 4; ++i)
            m_bytes.append(char((v >> (8 * i)) & 0xff));
    }
    QByteArray m_bytes;
};

// A minimal CT image whose every field a test can spoil.
struct ImageSpec {
    QByteArray seriesUid = "1.2.826.0.1.3680043.9.9999.2";
    QByteArray orientation = "1\\0\\0\\0\\1\\0";
    QByteArray position = "0\\0\\0";
    QByteArray frames;      // NumberOfFrames, absent when empty
    uint16_t rows = 4, columns = 4;
    uint16_t bitsAllocated = 16, bitsStored = 16, highBit = 15, pixelRepresentation = 1;
    int instance = 1;
    int paddingValue = -1;  // PixelPaddingValue when >= 0 (written as the raw 16-bit word)
    QByteArray intercept, slope; // RescaleIntercept / RescaleSlope when set
    QByteArray pixels;      // defaults to rows*columns zero words
    int64_t declaredPixelLength = -1; // overrides the PixelData length field
    QByteArray privateBlob; // a private OB element just before the pixel data, when set
};

// The dataset of ctImage, without preamble and meta group.
inline QByteArray ctDataset(const ImageSpec& s) {
    DicomBytes b;
    b.str(0x0008, 0x0016, "UI", "1.2.840.10008.5.1.4.1.1.2");
    b.str(0x0008, 0x0018, "UI", ("1.2.826.0.1.3680043.9.9999.3." + std::to_string(s.instance)).c_str());
    b.str(0x0008, 0x0060, "CS", "CT");
    b.element(0x0020, 0x000E, "UI", s.seriesUid);
    b.str(0x0020, 0x0013, "IS", std::to_string(s.instance).c_str());
    b.element(0x0020, 0x0032, "DS", s.position);
    b.element(0x0020, 0x0037, "DS", s.orientation);
    b.us(0x0028, 0x0002, 1);
    b.str(0x0028, 0x0004, "CS", "MONOCHROME2");
    if (!s.frames.isEmpty())
        b.element(0x0028, 0x0008, "IS", s.frames);
    b.us(0x0028, 0x0010, s.rows);
    b.us(0x0028, 0x0011, s.columns);
    b.str(0x0028, 0x0030, "DS", "0.5\\0.5");
    b.us(0x0028, 0x0100, s.bitsAllocated);
    b.us(0x0028, 0x0101, s.bitsStored);
    b.us(0x0028, 0x0102, s.highBit);
    b.us(0x0028, 0x0103, s.pixelRepresentation);
    if (s.paddingValue >= 0)
        b.us(0x0028, 0x0120, uint16_t(s.paddingValue));
    if (!s.intercept.isEmpty())
        b.element(0x0028, 0x1052, "DS", s.intercept);
    if (!s.slope.isEmpty())
        b.element(0x0028, 0x1053, "DS", s.slope);
    if (!s.privateBlob.isEmpty()) {
        b.str(0x0029, 0x0010, "LO", "FOVEA TEST");
        b.element(0x0029, 0x1010, "OB", s.privateBlob);
    }
    const QByteArray pixels =
        s.pixels.isNull() ? QByteArray(int(s.rows) * s.columns * (s.bitsAllocated / 8), '\0') : s.pixels;
    b.header(0x7FE0, 0x0010, s.bitsAllocated == 8 ? "OB" : "OW",
             s.declaredPixelLength >= 0 ? uint32_t(s.declaredPixelLength) : uint32_t(pixels.size()));
    b.raw(pixels);
    return b.bytes();
}

inline QByteArray ctImage(const ImageSpec& s) { return DicomBytes::fileStart().bytes() + ctDataset(s); }

inline constexpr char DeflatedTransferSyntax[] = "1.2.840.10008.1.2.1.99";

// A file in Deflated Explicit VR Little Endian: the meta group as is, the
// dataset as a raw deflate stream (RFC 1951: qCompress's zlib stream less
// its 4-byte size, 2-byte zlib header and 4-byte Adler-32).
inline QByteArray deflatedFile(const QByteArray& dataset, const char* sopClass = "1.2.840.10008.5.1.4.1.1.2") {
    return DicomBytes::fileStart(sopClass, DeflatedTransferSyntax).bytes() + qCompress(dataset, 9).mid(6).chopped(4);
}

// A DICOMDIR whose image records name these file IDs; items are written by
// hand, since (FFFE,E000) has no VR.
inline QByteArray dicomDirBytes(std::initializer_list<std::string> ids) {
    DicomBytes b = DicomBytes::fileStart("1.2.840.10008.1.3.10", "1.2.840.10008.1.2.1");
    QByteArray sequence;
    for (const std::string& id : ids) {
        DicomBytes item;
        item.str(0x0004, 0x1430, "CS", "IMAGE");
        item.str(0x0004, 0x1500, "CS", id.c_str());
        const auto n = uint32_t(item.bytes().size());
        sequence.append(QByteArray("\xFE\xFF\x00\xE0", 4));
        for (int i = 0; i < 4; ++i)
            sequence.append(char((n >> (8 * i)) & 0xff));
        sequence.append(item.bytes());
    }
    b.header(0x0004, 0x1220, "SQ", uint32_t(sequence.size())).raw(sequence);
    return b.bytes();
}

inline QByteArray words16(std::initializer_list<uint16_t> words) {
    QByteArray b;
    for (uint16_t w : words)
        b.append(char(w & 0xff)).append(char(w >> 8));
    return b;
}

} // namespace fovea::test
