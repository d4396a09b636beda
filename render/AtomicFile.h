#pragma once

#include <QByteArray>
#include <QString>

namespace fovea {

// Replaces `path` with `bytes` so that the file is always either the old
// one or the whole new one: the bytes go to "<path>.<pid>.part" beside it,
// every write checked, fsync'ed and closed (both checked), then renamed
// over the path and the folder fsync'ed. On any failure the part file is
// removed and the previous file is untouched; the parts of writers killed
// before (removeStalePartFiles) go first. Returns why not, in plain
// words naming the file ("cannot write scene.json: No space left on
// device"), empty on success.
//
// Not QSaveFile: Qt 6.4's commit() returned true on a full disk after its
// buffered flush had failed, and renamed an empty file over the previous
// one (tst_diskfull caught it).
QString writeFileAtomically(const QString& path, const QByteArray& bytes);

// Removes what a writer killed mid-write (SIGKILL, a power cut) left
// beside `path`: "<path>.<pid>.part" files whose process is gone. A live
// writer's part stays. Nothing ever reads a part file; this only frees its
// space. Returns how many were removed.
int removeStalePartFiles(const QString& path);

// The same for a folder: every "<name>.<pid>.part" in `folder` matching
// `pattern` whose process is gone (a killed retrieve's images, a killed
// cache build). Returns how many were removed.
int removeStalePartFilesIn(const QString& folder, const QString& pattern = QStringLiteral("*.part"));

} // namespace fovea
