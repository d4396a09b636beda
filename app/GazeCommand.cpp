// `fovea gaze SOURCE [--seconds S]`: smoothed gaze samples as JSON lines
// (DESIGN.md, "Command line"). Exit 2 when the source cannot be opened at
// all: open() fails (unknown scheme, missing or unreadable replay file, no
// display for the mouse, a malformed address), or it never connects during
// the whole run (nothing listens at opengaze://HOST:PORT). Errors before
// the first connection are kept for that one line; later ones (a drop, a
// malformed record) go to stderr as they come.
#include "CommandLine.h"
#include "Commands.h"

#include "GazeSession.h"

#include <QElapsedTimer>
#include <QEventLoop>
#include <QTimer>

#include <cmath>
#include <cstdio>

namespace fovea {
namespace {

// Long enough for any check, short enough to stay a valid timer interval.
constexpr double MaxSeconds = 24 * 3600;

bool parseSeconds(const QString& text, double* seconds) {
    bool ok = false;
    *seconds = text.toDouble(&ok);
    return ok && std::isfinite(*seconds) && *seconds > 0 && *seconds <= MaxSeconds;
}

void printSample(const GazeSample& s) {
    std::printf("{\"t\": %.4f, \"x\": %.6f, \"y\": %.6f, \"valid\": %s}\n", s.t, s.x, s.y,
                s.valid ? "true" : "false");
    std::fflush(stdout);
}

// The smoother gives only finite points, but a line out must be JSON
// whatever happens upstream ("nan" is none): a point that is not finite
// goes out as the last one printed, invalid, like a blink.
GazeSample printable(GazeSample s, const GazeSample& last) {
    if (!std::isfinite(s.t))
        s.t = last.t;
    if (!std::isfinite(s.x) || !std::isfinite(s.y)) {
        s.x = last.x;
        s.y = last.y;
        s.valid = false;
    }
    return s;
}

class GazeRun {
  public:
    GazeRun(const QString& source, double seconds) : m_source(source), m_seconds(seconds) {}
    int exec();

  private:
    void onError(const QString& message);
    void print(GazeSample s);

    QString m_source;
    double m_seconds;
    GazeSession m_session;
    QString m_lastPrinted;
    GazeSample m_lastPoint; // the screen centre, invalid, at t = 0 until the first
};

void GazeRun::print(GazeSample s) {
    m_lastPoint = printable(s, m_lastPoint);
    printSample(m_lastPoint);
}

void GazeRun::onError(const QString& message) {
    // Before the first connection the error is only kept (for the exit-2
    // line); repeats of the same one (each retry) are printed once.
    if (!m_session.hasConnected() || message == m_lastPrinted)
        return;
    m_lastPrinted = message;
    printError("gaze", message);
}

int GazeRun::exec() {
    QElapsedTimer clock;
    clock.start();
    QEventLoop loop;
    QObject::connect(&m_session, &GazeSession::errorOccurred, &loop,
                     [this](const QString& message) { onError(message); });
    QObject::connect(&m_session, &GazeSession::stateChanged, &loop, [&](GazeSource::State state) {
        if (state == GazeSource::State::Finished)
            loop.quit(); // a replay has nothing more to say
    });
    // Sample times count from the source's open(), which ends start(), and
    // no source delivers inside start(): the offset is the time until then.
    double offset = 0;
    QObject::connect(&m_session, &GazeSession::pointReady, &loop, [&](GazeSample s) {
        s.t += offset;
        print(s);
    });
    if (!m_session.start(m_source)) {
        printError("gaze", m_session.errorString());
        return ExitBadInput;
    }
    offset = double(clock.nsecsElapsed()) * 1e-9;
    if (m_session.state() != GazeSource::State::Finished) {
        QTimer::singleShot(int(std::ceil(m_seconds * 1000.0)), &loop, &QEventLoop::quit);
        loop.exec();
    }
    const bool connected = m_session.hasConnected();
    const QString why = m_session.errorString();
    m_session.stop();
    if (!connected) {
        printError("gaze", QStringLiteral("cannot open %1: %2")
                               .arg(m_source, why.isEmpty() ? QStringLiteral("it never connected") : why));
        return ExitBadInput;
    }
    return ExitOk;
}

} // namespace

int runGazeCommand(const QStringList& args) {
    QCommandLineParser parser;
    parser.setApplicationDescription(
        "Check an eye tracker: print smoothed gaze samples as JSON lines\n"
        "{\"t\": s, \"x\": 0..1, \"y\": 0..1, \"valid\": bool} (t since the start; x, y in\n"
        "screen fractions from the top-left).");
    parser.addPositionalArgument("source", "mouse, replay:FILE.csv or opengaze://HOST:PORT");
    parser.addOption({"seconds", "Stop after S seconds (default 10).", "S", "10"});
    if (const int code = parseSubcommand(parser, "gaze", args, 1); code >= 0)
        return code;
    double seconds = 0;
    if (!parseSeconds(parser.value("seconds"), &seconds)) {
        printError("gaze", QStringLiteral("--seconds must be a number of seconds above 0, got '%1'")
                               .arg(parser.value("seconds")));
        return ExitUsage;
    }
    GazeRun run(parser.positionalArguments().first(), seconds);
    return run.exec();
}

} // namespace fovea
