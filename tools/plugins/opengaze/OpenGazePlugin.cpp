// The Open Gaze API plugin (Gazepoint): SOURCE "opengaze://HOST:PORT".
#include "OpenGazeSource.h"

#include <QUrl>

namespace fovea {

class OpenGazePlugin : public QObject, public GazeSourceFactory {
    Q_OBJECT
    Q_PLUGIN_METADATA(IID "org.fovea.GazeSource/1.0" FILE "opengaze.json")
    Q_INTERFACES(fovea::GazeSourceFactory)
  public:
    GazeSource* create(const QString& source, QObject* parent, QString* error) override {
        const QUrl url(source.trimmed(), QUrl::StrictMode);
        const bool pathless = url.path().isEmpty() || url.path() == QLatin1String("/");
        if (!url.isValid() || url.scheme() != QLatin1String("opengaze") || url.host().isEmpty() ||
            !pathless || url.port() == 0) {
            *error = QStringLiteral("expected opengaze://HOST:PORT, got '%1'").arg(source);
            return nullptr;
        }
        const int port = url.port(OpenGazeSource::DefaultPort);
        return new OpenGazeSource(url.host(), quint16(port), parent);
    }
};

} // namespace fovea

#include "OpenGazePlugin.moc"
