#pragma once

#include "PacsNode.h"

#include <QList>
#include <QString>

namespace fovea {

// A PACS the user configured, by the name shown in the study browser.
struct NamedPacsNode {
    QString name;
    PacsNode node;
};

// Fovea's PACS settings (QSettings "pacs/..."): the nodes (a DICOMweb
// node's user and the names of its secret and CA files, never a secret),
// Fovea's own AE
// title, the port of its storage SCP and whether to retrieve by C-MOVE
// (else C-GET).
struct PacsPreferences {
    QList<NamedPacsNode> nodes;
    QString ownAeTitle = QStringLiteral("FOVEA");
    int storagePort = 11112;
    bool retrieveByMove = false;

    PacsSettings clientSettings() const;
};

// How a DICOMweb node signs in, from the settings page's cells: with a
// user the secret file holds the password, without one a bearer token.
WebAccess webAccess(const QString& user, const QString& secretFile, const QString& caFile);

// Entries that do not parse are dropped, so a hand-edited setting cannot
// reach the network unchecked.
PacsPreferences loadPacsPreferences();
// Why the settings could not be written, in plain words naming the file
// (a full disk: QSettings keeps the previous file); empty when saved.
QString savePacsPreferences(const PacsPreferences& preferences);

} // namespace fovea
