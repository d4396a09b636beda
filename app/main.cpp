#include "Commands.h"
#include "GuardedApplication.h"
#include "ImageFile.h"
#include "MainWindow.h"
#include "MemoryBudget.h"
#include "Version.h"
#include "ViewArea.h"
#include "VolumeView.h"

#include <QApplication>
#include <QGuiApplication>
#include <QCommandLineParser>
#include <QAction>
#include <QDockWidget>
#include <QFileInfo>
#include <QTimer>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <optional>
#include <utility>

namespace {

using namespace fovea;

struct GuiOptions {
    QString path = QStringLiteral("phantom:cenovix");
    QString screenshot;
    std::optional<StandardView> view;
    QString dock; // objectName of a dock to bring to the front
    std::optional<bool> sliceLayout; // --layout: slices or 3d; none keeps the saved one
    std::optional<Mat3> sliceTilt;   // --slice-tilt: the oblique planes' turn
};

// "AXIS:DEGREES" with AXIS lr, ap or si (the patient's left-right,
// anterior-posterior or superior-inferior axis).
std::optional<Mat3> sliceTiltNamed(const QString& text) {
    const QStringList parts = text.split(':');
    if (parts.size() != 2)
        return std::nullopt;
    const QString axis = parts[0].toLower();
    const Vec3 about = axis == "lr" ? Vec3{1, 0, 0} : axis == "ap" ? Vec3{0, 1, 0} : axis == "si" ? Vec3{0, 0, 1} : Vec3{};
    bool ok = false;
    const double degrees = parts[1].toDouble(&ok);
    if (norm(about) == 0 || !ok || !std::isfinite(degrees) || std::abs(degrees) > 180)
        return std::nullopt;
    return rotationAbout(about, degrees * 3.14159265358979323846 / 180.0);
}

std::optional<StandardView> standardViewNamed(const QString& name) {
    for (StandardView v : AllStandardViews)
        if (name == QLatin1String(standardViewName(v)))
            return v;
    return std::nullopt;
}

// Parses the workstation's own options; returns an exit code when done.
int parseGuiOptions(int argc, char** argv, GuiOptions& options) {
    QCoreApplication app(argc, argv);
    QCommandLineParser parser;
    parser.setApplicationDescription(
        "Fovea: hybrid CPU-GPU volume ray casting for large CT/MR volumes.\n\n"
        "Subcommands (run 'fovea COMMAND --help'):\n"
        "  info PATH [--series UID]      describe image series as JSON\n"
        "  render SCENE.json --out F.png render one frame headless\n"
        "  gaze SOURCE [--seconds S]     check an eye tracker\n"
        "  pacs echo|find|get NODE ...   talk to a PACS (NODE: AET@HOST:PORT)");
    parser.addHelpOption();
    parser.addVersionOption();
    parser.addPositionalArgument("path", "Volume to open: a DICOM folder/file, DICOMDIR, NRRD, "
                                         "MHA, NIfTI or phantom:NAME (default phantom:cenovix), or a "
                                         "scene file (.json) to open whole.",
                                 "[PATH]");
    const QCommandLineOption screenshot(
        "screenshot", "Open the workstation, write its window to FILE once the first frame shows, and quit.",
        "FILE");
    parser.addOption(screenshot);
    const QCommandLineOption view("view", "Show this standard view once the volume is open: anterior, posterior, "
                                          "left, right, superior or inferior.", "NAME");
    parser.addOption(view);
    const QCommandLineOption dock("dock", "Bring this dock to the front (its objectName, e.g. transferFunctionDock).",
                                  "NAME");
    parser.addOption(dock);
    const QCommandLineOption layout("layout", "Open on this layout: 3d (the 3-D view alone) or slices (3-D with "
                                              "axial, coronal and sagittal slice views).", "NAME");
    parser.addOption(layout);
    const QCommandLineOption sliceTilt("slice-tilt", "Turn the slice planes (oblique MPR) by DEGREES about a patient "
                                                     "axis: lr, ap or si, e.g. lr:30.", "AXIS:DEGREES");
    parser.addOption(sliceTilt);
    if (!parser.parse(app.arguments())) {
        std::fprintf(stderr, "fovea: %s\n", qPrintable(parser.errorText()));
        return ExitUsage;
    }
    if (parser.isSet("help")) {
        std::fputs(qPrintable(parser.helpText()), stdout);
        return ExitOk;
    }
    if (parser.isSet("version")) {
        std::printf("fovea %s\n", FOVEA_VERSION);
        return ExitOk;
    }
    const QStringList positional = parser.positionalArguments();
    if (positional.size() > 1) {
        std::fprintf(stderr, "fovea: expected at most one PATH, got %lld\n", qlonglong(positional.size()));
        return ExitUsage;
    }
    if (!positional.isEmpty())
        options.path = positional.first();
    options.screenshot = parser.value(screenshot);
    if (parser.isSet(view)) {
        options.view = standardViewNamed(parser.value(view));
        if (!options.view) {
            std::fprintf(stderr, "fovea: --view: no standard view '%s'\n", qPrintable(parser.value(view)));
            return ExitUsage;
        }
    }
    options.dock = parser.value(dock);
    if (parser.isSet(layout)) {
        const QString name = parser.value(layout);
        if (name != "3d" && name != "slices") {
            std::fprintf(stderr, "fovea: --layout: no layout '%s' (3d or slices)\n", qPrintable(name));
            return ExitUsage;
        }
        options.sliceLayout = name == "slices";
    }
    if (parser.isSet(sliceTilt)) {
        options.sliceTilt = sliceTiltNamed(parser.value(sliceTilt));
        if (!options.sliceTilt) {
            std::fprintf(stderr, "fovea: --slice-tilt: '%s' is not AXIS:DEGREES (lr, ap or si; -180 to 180)\n",
                         qPrintable(parser.value(sliceTilt)));
            return ExitUsage;
        }
    }
    return -1;
}

bool haveDisplay() {
    const QByteArray platform = qgetenv("QT_QPA_PLATFORM");
    if (!platform.isEmpty() && !platform.startsWith("xcb") && !platform.startsWith("wayland"))
        return true;
    return !qEnvironmentVariableIsEmpty("DISPLAY") || !qEnvironmentVariableIsEmpty("WAYLAND_DISPLAY");
}

bool wantsPointer(int argc, char** argv) {
    for (int i = 2; i < argc; ++i)
        if (std::strcmp(argv[i], "mouse") == 0)
            return true;
    return false;
}

int runWorkstation(int argc, char** argv, const GuiOptions& options) {
    setDefaultSurfaceFormat();
    GuardedApplication app(argc, argv);
    applyMemoryBudget({}); // the setting, else a quarter of the RAM left free
    MainWindow window;
    QObject::connect(&app, &GuardedApplication::uncaughtError, &window, &MainWindow::showError);
    window.placeOnScreen();
    window.show();
    int exitCode = ExitOk;
    if (!options.screenshot.isEmpty()) {
        QObject::connect(&window, &MainWindow::loadFailed, &app, [&](const QString& message) {
            std::fprintf(stderr, "fovea: %s\n", qPrintable(message));
            exitCode = ExitBadInput;
            app.quit();
        });
        QObject::connect(&window, &MainWindow::renderIdle, &app, [&, taken = false]() mutable {
            if (std::exchange(taken, true))
                return;
            // Let the window finish painting the docks around the view.
            QTimer::singleShot(200, &app, [&] {
                const QString path = QFileInfo(options.screenshot).absoluteFilePath();
                if (const QString error = writeImageFile(window.grab().toImage(), path); error.isEmpty()) {
                    std::printf("fovea: wrote the workstation's first frame to %s\n", qPrintable(path));
                } else {
                    std::fprintf(stderr, "fovea: %s\n", qPrintable(error));
                    exitCode = ExitBadInput;
                }
                app.quit();
            });
        });
    }
    if (options.view)
        QObject::connect(&window, &MainWindow::volumeLoaded, &window,
                         [&window, v = *options.view] { window.showStandardView(v); });
    if (options.sliceTilt)
        QObject::connect(&window, &MainWindow::volumeLoaded, &window,
                         [&window, tilt = *options.sliceTilt] { window.viewArea()->setTilt(tilt); });
    if (options.sliceLayout)
        if (auto* action = window.findChild<QAction*>("sliceLayoutAction"))
            action->setChecked(*options.sliceLayout);
    if (!options.dock.isEmpty()) {
        auto* dock = window.findChild<QDockWidget*>(options.dock);
        if (!dock) {
            std::fprintf(stderr, "fovea: --dock: no dock '%s'\n", qPrintable(options.dock));
            return ExitUsage;
        }
        dock->show();
        dock->raise();
    }
    // A scene file opens as a whole scene (its volume, TF, camera, ...).
    if (options.path.endsWith(QLatin1String(".json"), Qt::CaseInsensitive)) {
        if (!window.loadScene(options.path)) {
            std::fprintf(stderr, "fovea: %s\n", qPrintable(window.lastError()));
            return ExitBadInput;
        }
    } else {
        window.openVolume(options.path);
    }
    const int rc = app.exec();
    return exitCode != ExitOk ? exitCode : rc;
}

// Each subcommand, or the workstation; may throw.
int run(int argc, char** argv) {
    QCoreApplication::setApplicationName("fovea");
    QCoreApplication::setOrganizationName("Fovea");
    QCoreApplication::setApplicationVersion(FOVEA_VERSION);

    const QString command = argc > 1 ? QString::fromLocal8Bit(argv[1]) : QString();
    if (command == "pacs") {
        QCoreApplication app(argc, argv);
        return runPacsCommand(QCoreApplication::arguments().mid(2));
    }
    if (command == "movie") { // the CPU pass only: no display needed
        QCoreApplication app(argc, argv);
        return runMovieCommand(QCoreApplication::arguments().mid(2));
    }
    if (command == "info" || command == "render" || command == "gaze") {
        // `fovea gaze mouse` reads the pointer and the gpu and hybrid modes of
        // `render` need a GL context: both take a GUI application, which
        // takes a display. Everything else runs without one.
        const bool gui = command == "render" || (command == "gaze" && wantsPointer(argc, argv));
        const std::unique_ptr<QCoreApplication> app =
            gui && haveDisplay()
                ? std::make_unique<QGuiApplication>(argc, argv)
                : std::make_unique<QCoreApplication>(argc, argv);
        const QStringList args = QCoreApplication::arguments().mid(2);
        if (command == "info")
            return runInfoCommand(args);
        if (command == "render")
            return runRenderCommand(args);
        return runGazeCommand(args);
    }

    GuiOptions options;
    if (const int code = parseGuiOptions(argc, argv, options); code >= 0)
        return code;
    if (!haveDisplay()) {
        std::fprintf(stderr, "fovea: no display to open the workstation on; run it under "
                             "xvfb-run, or render headless with 'fovea render'\n");
        return ExitBadInput;
    }
    return runWorkstation(argc, argv, options);
}

} // namespace

// The last barrier: whatever escapes a subcommand or the workstation (an
// ITK or standard exception, anything else) is one line on stderr and exit
// 2, never `terminate`.
int main(int argc, char** argv) {
    try {
        return run(argc, argv);
    } catch (const std::bad_alloc&) {
        std::fprintf(stderr, "fovea: out of memory\n");
    } catch (const std::exception& e) {
        std::fprintf(stderr, "fovea: %s\n", QString::fromUtf8(e.what()).simplified().toLocal8Bit().constData());
    } catch (...) {
        std::fprintf(stderr, "fovea: an unknown error stopped the program\n");
    }
    return ExitBadInput;
}
