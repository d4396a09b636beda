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

// Fovea's PACS settings (QSettings "pacs/..."): the nodes, Fovea's own AE
// title, the port of its storage SCP and whether to retrieve by C-MOVE
// (else C-GET).
struct PacsPreferences {
    QList<NamedPacsNode> nodes;
    QString ownAeTitle = QStringLiteral("FOVEA");
    int storagePort = 11112;
    bool retrieveByMove = false;

    PacsSettings clientSettings() const;
};

// Entries that do not parse are dropped, so a hand-edited setting cannot
// reach the network unchecked.
PacsPreferences loadPacsPreferences();
void savePacsPreferences(const PacsPreferences& preferences);

} // namespace fovea
