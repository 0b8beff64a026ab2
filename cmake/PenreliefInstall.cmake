# Installing penrelief like a tool: the binary in PREFIX/bin, its data
# (machines, scenes, the DEM the scenes draw) in PREFIX/share/penrelief, found
# from the binary's own place (core/data_dir.h); man pages written by help2man
# from the --help text; bash completion from `penrelief completion bash`; the
# README and docs/ in PREFIX/share/doc/penrelief. `cpack` makes the .deb.
include(GNUInstallDirs)
set(PENRELIEF_DATA_DIRS machines scenes data)

# The build tree mirrors the installed layout: BUILD/share/penrelief links to
# the sources, so build/app/penrelief finds its data the way an installed one does.
file(MAKE_DIRECTORY ${PROJECT_BINARY_DIR}/share/penrelief)
foreach(dir IN LISTS PENRELIEF_DATA_DIRS)
  file(CREATE_LINK ${PROJECT_SOURCE_DIR}/${dir} ${PROJECT_BINARY_DIR}/share/penrelief/${dir}
    SYMBOLIC)
endforeach()

find_program(HELP2MAN help2man REQUIRED)
set(man_dir ${PROJECT_BINARY_DIR}/man/man1)
add_custom_command(OUTPUT ${man_dir}/penrelief.1.gz
  COMMAND ${PROJECT_SOURCE_DIR}/tools/man_pages.sh $<TARGET_FILE:penrelief> ${man_dir}
  DEPENDS penrelief ${PROJECT_SOURCE_DIR}/tools/man_pages.sh
  COMMENT "Writing the man pages from penrelief's --help")
set(completion ${PROJECT_BINARY_DIR}/completion/penrelief)
add_custom_command(OUTPUT ${completion}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${PROJECT_BINARY_DIR}/completion
  COMMAND $<TARGET_FILE:penrelief> completion bash > ${completion}.tmp
  COMMAND ${CMAKE_COMMAND} -E rename ${completion}.tmp ${completion}
  DEPENDS penrelief
  COMMENT "Writing the bash completion script")
add_custom_target(penrelief_docs ALL DEPENDS ${man_dir}/penrelief.1.gz ${completion})

install(TARGETS penrelief RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY machines scenes DESTINATION ${CMAKE_INSTALL_DATADIR}/penrelief)
# Only the DEM the scenes draw (and the sources of all of them): the rest is for tests.
install(FILES data/zion_srtm.tif data/SOURCES.md DESTINATION ${CMAKE_INSTALL_DATADIR}/penrelief/data)
install(DIRECTORY ${man_dir}/ DESTINATION ${CMAKE_INSTALL_MANDIR}/man1 FILES_MATCHING PATTERN "*.1.gz")
install(FILES ${completion} DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions)
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY docs DESTINATION ${CMAKE_INSTALL_DOCDIR})

# The .deb: its Depends are the Debian runtime packages of the libraries the
# binary links (dpkg-shlibdeps); Mesa's drivers are loaded at run time, so
# the preview and the GL back end recommend them.
set(PENRELIEF_MAINTAINER "penrelief developers <penrelief@invalid>" CACHE STRING
  "The Maintainer field of the .deb")
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME penrelief)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
  "pen-and-ink terrain drawings from real elevation data, plotted on pen plotters")
set(CPACK_DEBIAN_PACKAGE_DESCRIPTION
  "penrelief turns a DEM in any format GDAL reads into a pen-and-ink drawing\n\
of the terrain (silhouettes and drainage form lines after J. E. Mower, or\n\
hachures), plans it for a GRBL pen plotter, and plots it on the device or on\n\
a virtual GRBL plotter.")
set(CPACK_PACKAGE_CONTACT ${PENRELIEF_MAINTAINER})
set(CPACK_DEBIAN_PACKAGE_MAINTAINER ${PENRELIEF_MAINTAINER})
set(CPACK_DEBIAN_PACKAGE_SECTION graphics)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS
  "libegl1, libegl-mesa0, libgl1-mesa-dri, libglx-mesa0, bash-completion")
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_STRIP_FILES ON)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
include(CPack)
