// Soak: one MainWindow opens a DICOM series again and again (each open
// replaces, and so closes, the volume before), renders a frame each time,
// and reports the resident set after every cycle. A leak of a volume, a
// context or a cache shows as a peak that keeps climbing.
//   fovea_soak [--cycles N] [--slices K] [--check]
// --check exits 1 when the peak RSS after the last cycle exceeds the peak
// after the tenth by more than 5 % (the acceptance), or when it grew
// by half the series' voxel bytes a cycle or more (a leaked volume, which 5 %
// of a Qt and GL process would hide on a small series). Run under Xvfb.
#include "DicomTestUtil.h"
#include "DicomWriter.h"
#include "VolumeView.h"
#include "WorkstationCheck.h"

#include <QApplication>
#include <QCommandLineParser>
#include <QFile>
#include <QSettings>
#include <QTemporaryDir>

#include <cstdio>

using namespace fovea;

namespace {

int64_t statusKib(const char* key) {
    QFile status("/proc/self/status");
    if (!status.open(QIODevice::ReadOnly))
        return 0;
    for (const QByteArray& line : status.readAll().split('\n'))
        if (line.startsWith(key))
            return line.mid(int(qstrlen(key))).trimmed().split(' ').front().toLongLong();
    return 0;
}

bool openAndRender(MainWindow& window, const QString& series) {
    QSignalSpy loaded(&window, &MainWindow::volumeLoaded);
    window.openVolume(series);
    return loaded.wait(test::WorkstationTimeout) && test::waitIdle(window);
}

} // namespace

int main(int argc, char** argv) {
    setDefaultSurfaceFormat();
    QApplication app(argc, argv);
    QCommandLineParser parser;
    parser.addOptions({{"cycles", "Open-render-close cycles.", "N", "100"},
                       {"slices", "Slices of the 64x64 phantom series.", "K", "64"},
                       {"check", "Exit 1 if the last peak exceeds the tenth's by 5 %."}});
    parser.process(app);
    const int cycles = std::max(parser.value("cycles").toInt(), 10);
    const int slices = std::clamp(parser.value("slices").toInt(), 1, 64);
    // Each cycle renders its frame, not the refinement of the whole view.
    QCoreApplication::setOrganizationName("FoveaBench");
    QSettings().setValue("render/progressiveRefinement", false);
    QTemporaryDir dir;
    writeDicomSeries(test::smallPhantom(slices), dir.path().toStdString());
    MainWindow window;
    window.resize(900, 600);
    window.show();
    if (!QTest::qWaitForWindowExposed(&window))
        return 2;
    std::printf("cycle,rss_kib,peak_kib\n");
    int64_t tenth = 0, last = 0;
    for (int cycle = 1; cycle <= cycles; ++cycle) {
        if (!openAndRender(window, dir.path())) {
            std::fprintf(stderr, "fovea_soak: cycle %d: the series did not open and render\n", cycle);
            return 2;
        }
        last = statusKib("VmHWM:");
        if (cycle == 10)
            tenth = last;
        std::printf("%d,%lld,%lld\n", cycle, qlonglong(statusKib("VmRSS:")), qlonglong(last));
        std::fflush(stdout);
    }
    const double growth = tenth > 0 ? double(last) / double(tenth) - 1.0 : 0.0;
    const double volumeKib = 64.0 * 64.0 * slices * 2.0 / 1024.0;
    const double perCycleKib = double(last - tenth) / double(cycles - 10 > 0 ? cycles - 10 : 1);
    std::fprintf(stderr,
                 "fovea_soak: peak RSS %lld KiB after cycle 10, %lld KiB after cycle %d (%+.1f %%, %.0f KiB a cycle; "
                 "the series is %.0f KiB)\n",
                 qlonglong(tenth), qlonglong(last), cycles, 100.0 * growth, perCycleKib, volumeKib);
    const bool leaking = growth > 0.05 || perCycleKib >= 0.5 * volumeKib;
    return parser.isSet("check") && leaking ? 1 : 0;
}
