#include "LibraryVersions.h"

#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dcuid.h>
#include <itkVersion.h>

namespace fovea {

std::string dcmtkVersion() { return OFFIS_DCMTK_VERSION; }

std::string itkVersion() { return itk::Version::GetITKVersion(); }

} // namespace fovea
