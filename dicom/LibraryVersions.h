#pragma once

#include <string>

namespace fovea {

// The versions of the libraries the loader is built on, for Help → About.
std::string dcmtkVersion();
std::string itkVersion();

} // namespace fovea
