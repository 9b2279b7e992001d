# The Debian package: `cpack -G DEB` in a build configured with -DCMAKE_INSTALL_PREFIX=/usr
# (README.md, "Installing"). What `cmake --install` puts in place goes into the package; the
# dependencies come from dpkg-shlibdeps; the maintainer scripts make the user and the folders,
# reload udev and systemd, and enable the kiosk only when asked.
if(NOT CMAKE_INSTALL_PREFIX STREQUAL "/usr")
  message(STATUS "furrow: install prefix ${CMAKE_INSTALL_PREFIX}: configure with -DCMAKE_INSTALL_PREFIX=/usr to package")
endif()

set(furrow_debian ${CMAKE_CURRENT_SOURCE_DIR}/debian)
# The changelog and copyright every Debian package carries, compressed as policy wants.
set(furrow_changelog_gz ${CMAKE_CURRENT_BINARY_DIR}/changelog.Debian.gz)
add_custom_command(OUTPUT ${furrow_changelog_gz}
  COMMAND gzip -n -9 -c ${furrow_debian}/changelog > ${furrow_changelog_gz}
  DEPENDS ${furrow_debian}/changelog)
add_custom_target(furrow_changelog ALL DEPENDS ${furrow_changelog_gz})
install(FILES ${furrow_changelog_gz} ${furrow_debian}/copyright DESTINATION ${CMAKE_INSTALL_DATAROOTDIR}/doc/furrow)

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME furrow)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_DEBIAN_PACKAGE_RELEASE 1)  # the packaging's own revision (debian/changelog)
set(CPACK_PACKAGE_CONTACT "Furrow maintainers <maintainers@users.noreply.furrow.example>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "pen-tablet drawing kiosk that hatches strokes onto 3D objects")
set(CPACK_PACKAGE_DESCRIPTION "Furrow lets museum visitors paint a 3D object with a pen: what they draw,\nand turtle-graphics fractal curves, is painted onto the object's surface as\nhatching. It runs unattended as a systemd service on the console (KMS/DRM),\nreads pen tablets over USB HID, evdev or libusb, and keeps every finished\nstroke in a journal so that a restart shows the same picture.")
set(CPACK_PACKAGING_INSTALL_PREFIX ${CMAKE_INSTALL_PREFIX})
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION graphics)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
# systemd-sysusers and systemd-tmpfiles run from postinst (deb-systemd-helper, which enables the
# unit, is in the essential init-system-helpers).
set(CPACK_DEBIAN_PACKAGE_DEPENDS "systemd")
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA
  ${furrow_debian}/conffiles ${furrow_debian}/postinst ${furrow_debian}/prerm ${furrow_debian}/postrm)
set(CPACK_STRIP_FILES ON)
include(CPack)
