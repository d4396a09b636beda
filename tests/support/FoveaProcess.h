#pragma once

// Runs the fovea program as a process, the way a user or a script does, for
// the command-line suites.

#include <QByteArray>
#include <QDir>
#include <QFile>
#include <QProcess>
#include <QString>
#include <QStringList>

namespace fovea::test {

struct ProcessRun {
    int code;           // exit code; -1 timed out, -2 crashed
    QByteArray out, err;
};

// `withDisplay` false removes DISPLAY, WAYLAND_DISPLAY and QT_QPA_PLATFORM.
inline ProcessRun runFovea(const QStringList& args, bool withDisplay = true, int timeoutMs = 300000) {
    QProcess p;
    QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
    if (!withDisplay) {
        env.remove("DISPLAY");
        env.remove("WAYLAND_DISPLAY");
        env.remove("QT_QPA_PLATFORM");
    }
    p.setProcessEnvironment(env);
    p.start(FOVEA_BINARY, args);
    if (!p.waitForFinished(timeoutMs)) {
        p.kill();
        return {-1, {}, "timed out"};
    }
    return {p.exitStatus() == QProcess::NormalExit ? p.exitCode() : -2, p.readAllStandardOutput(),
            p.readAllStandardError()};
}

// Writes `bytes` to `dir`/`name`; returns the path (empty on failure).
inline QString writeFile(const QDir& dir, const char* name, const QByteArray& bytes) {
    QFile f(dir.filePath(name));
    if (!f.open(QIODevice::WriteOnly))
        return {};
    f.write(bytes);
    return f.fileName();
}

} // namespace fovea::test
