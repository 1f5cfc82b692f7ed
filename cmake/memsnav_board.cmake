# The recorder at boot on the unit's board (docs/board.md): a systemd unit, the script it runs and its
# settings, installed with the tool (and so in the .deb), never enabled by the install.
#
#   PREFIX/libexec/memsnav/memsnav-record-boot        picks runs/<UTC timestamp>.db, runs memsnav record
#   PREFIX/lib/systemd/system/memsnav-record.service  ExecStart= names the script above under PREFIX
#   /etc/memsnav/record.env (PREFIX/etc/... unless PREFIX is /usr)   source, controls, runs folder
#
# The unit and /etc are decided when installing, not when configuring: `cmake --install --prefix DIR`
# (and scripts/check_install.sh) writes only under DIR, while CPack installs with the /usr prefix and
# so puts the settings in /etc, where Debian wants them (a conffile: packaging/debian/conffiles).
set(MEMSNAV_BOARD_DIR ${PROJECT_SOURCE_DIR}/packaging/systemd)
install(PROGRAMS ${MEMSNAV_BOARD_DIR}/memsnav-record-boot
  DESTINATION ${CMAKE_INSTALL_LIBEXECDIR}/memsnav COMPONENT memsnav)
install(CODE "set(_memsnav_board_dir \"${MEMSNAV_BOARD_DIR}\")
set(_memsnav_board_tmp \"${PROJECT_BINARY_DIR}/board-install\")
set(_memsnav_libexec_rel \"${CMAKE_INSTALL_LIBEXECDIR}\")
set(_memsnav_doc_rel \"${CMAKE_INSTALL_DOCDIR}\")" COMPONENT memsnav)
install(CODE [[
  if(CMAKE_INSTALL_PREFIX STREQUAL "/usr")
    set(_memsnav_etc /etc)
  else()
    set(_memsnav_etc "${CMAKE_INSTALL_PREFIX}/etc")
  endif()
  set(MEMSNAV_LIBEXECDIR "${CMAKE_INSTALL_PREFIX}/${_memsnav_libexec_rel}/memsnav")
  set(MEMSNAV_DOCDIR "${CMAKE_INSTALL_PREFIX}/${_memsnav_doc_rel}")
  configure_file("${_memsnav_board_dir}/memsnav-record.service.in"
    "${_memsnav_board_tmp}/memsnav-record.service" @ONLY)
  file(INSTALL DESTINATION "${CMAKE_INSTALL_PREFIX}/lib/systemd/system" TYPE FILE
    FILES "${_memsnav_board_tmp}/memsnav-record.service")
  file(INSTALL DESTINATION "${_memsnav_etc}/memsnav" TYPE FILE FILES "${_memsnav_board_dir}/record.env")
]] COMPONENT memsnav)

# Debian maintainer scripts: /etc/memsnav/record.env is a conffile (upgrades keep local edits); the
# scripts reload systemd and stop a running recorder before removal. They do not enable the unit.
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA
  ${PROJECT_SOURCE_DIR}/packaging/debian/conffiles
  ${PROJECT_SOURCE_DIR}/packaging/debian/postinst
  ${PROJECT_SOURCE_DIR}/packaging/debian/prerm
  ${PROJECT_SOURCE_DIR}/packaging/debian/postrm)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
