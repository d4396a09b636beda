// The mouse gaze plugin: SOURCE "mouse".
#include "MouseGazeSource.h"

namespace fovea {

class MouseGazePlugin : public QObject, public GazeSourceFactory {
    Q_OBJECT
    Q_PLUGIN_METADATA(IID "org.fovea.GazeSource/1.0" FILE "mouse.json")
    Q_INTERFACES(fovea::GazeSourceFactory)
  public:
    GazeSource* create(const QString& source, QObject* parent, QString* error) override {
        if (source.trimmed().compare(QLatin1String("mouse"), Qt::CaseInsensitive) != 0) {
            *error = QStringLiteral("the mouse source takes no arguments: '%1'").arg(source);
            return nullptr;
        }
        return new MouseGazeSource(parent);
    }
};

} // namespace fovea

#include "MousePlugin.moc"
