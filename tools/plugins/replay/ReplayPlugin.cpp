// The replay gaze plugin: SOURCE "replay:FILE.csv".
#include "ReplayGazeSource.h"

namespace fovea {

class ReplayGazePlugin : public QObject, public GazeSourceFactory {
    Q_OBJECT
    Q_PLUGIN_METADATA(IID "org.fovea.GazeSource/1.0" FILE "replay.json")
    Q_INTERFACES(fovea::GazeSourceFactory)
  public:
    GazeSource* create(const QString& source, QObject* parent, QString* error) override {
        const QString path = source.section(QLatin1Char(':'), 1);
        if (path.isEmpty()) {
            *error = QStringLiteral("expected replay:FILE.csv, got '%1'").arg(source);
            return nullptr;
        }
        return new ReplayGazeSource(path, parent);
    }
};

} // namespace fovea

#include "ReplayPlugin.moc"
