# CPack: a .deb that installs /usr/bin/fovea, the desktop entry and the icon.
set(CPACK_GENERATOR "DEB")
set(CPACK_PACKAGE_NAME "fovea")
set(CPACK_PACKAGE_VENDOR "Fovea")
set(CPACK_PACKAGE_CONTACT "Fovea developers <fovea@localhost>")
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "Fovea developers <fovea@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
set(CPACK_PACKAGE_VERSION "${PROJECT_VERSION}")
set(CPACK_PACKAGING_INSTALL_PREFIX "/usr")
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION "science")
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
# Loaded at run time, so dpkg-shlibdeps cannot see them: Qt's platform
# plugins (xcb) and SQLite driver (the study index), Mesa's GL drivers, and
# DCMTK's data dictionary.
set(CPACK_DEBIAN_PACKAGE_DEPENDS "qt6-qpa-plugins, qt6-image-formats-plugins, libgl1-mesa-dri, libdcmtk17, libqt6sql6-sqlite")
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "xvfb, xauth, ffmpeg") # ffmpeg: fovea movie --out FILE.mp4
set(CPACK_STRIP_FILES ON)
include(CPack)
