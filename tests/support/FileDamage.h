#pragma once

// Damage done to a file on purpose, for the tests that check it is noticed.
#include <QFile>
#include <QTest>

namespace fovea::test {

// Flips the bits of the byte at `at` (0x5a: never a no-op).
inline void flipByte(const QString& path, qint64 at) {
    QFile f(path);
    QVERIFY(f.open(QIODevice::ReadWrite));
    QVERIFY(f.seek(at));
    char c = 0;
    QVERIFY(f.getChar(&c));
    QVERIFY(f.seek(at));
    QVERIFY(f.putChar(char(c ^ 0x5a)));
}

} // namespace fovea::test
