# Install layout and the build tree that mirrors it.
#
# The tool finds its data as <folder of the executable>/${MEMSNAV_DATA_RELDIR} (or $MEMSNAV_DATA_DIR);
# see include/memsnav/io/data_dir.hpp. MEMSNAV_DATA_RELDIR is the path from the installed bin folder to
# the installed data folder (GNUInstallDirs: ../share/memsnav). No source path is compiled into the tool.
set(MEMSNAV_INSTALL_DATADIR ${CMAKE_INSTALL_DATADIR}/memsnav)
file(RELATIVE_PATH MEMSNAV_DATA_RELDIR ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_DATADIR}/memsnav)

# The build tree looks like an install: executables in <build>/bin (tests in <build>/tests, the same
# depth), data in <build>/bin/${MEMSNAV_DATA_RELDIR} as links to the source folders, so the one lookup
# rule works unchanged in a build tree and edits to the source data are seen without reconfiguring.
set(MEMSNAV_BUILD_DATADIR ${PROJECT_BINARY_DIR}/bin/${MEMSNAV_DATA_RELDIR})
cmake_path(NORMAL_PATH MEMSNAV_BUILD_DATADIR)
set(MEMSNAV_DATA_FOLDERS profiles scenarios data)
file(MAKE_DIRECTORY ${MEMSNAV_BUILD_DATADIR})
foreach(d ${MEMSNAV_DATA_FOLDERS})
  file(CREATE_LINK ${PROJECT_SOURCE_DIR}/${d} ${MEMSNAV_BUILD_DATADIR}/${d} SYMBOLIC)  # replaces a stale link
endforeach()
