# Install layout (docs/architecture.md, "Several hosts"; README.md, "Installing"):
#   P/bin/gustguard-*                    the programs
#   P/share/gustguard/launch.sh          the launcher, launch/ its helpers; it runs P/bin's programs
#   P/share/gustguard/{params,scenarios,qos,reference,security,tools,experiments,netem}/
#   P/share/doc/gustguard/               copyright, changelog.gz (what a Debian package must hold)
# share/gustguard mirrors deploy/ of the checkout, so launch.sh and its helpers find each other
# the same way in both. A program finds its data as <its directory>/../share/gustguard/<sub>
# (libs/config data_dir.hpp): no path of the build machine is compiled in, and a prefix moved
# elsewhere still works. The build tree gets the same layout (build/share/gustguard, links into
# deploy/), so build/bin/X, build/tests/X and P/bin/X resolve their data alike.
include(GNUInstallDirs)
# `cmake --install` and CPack take the tree as it is built: the install does not build `all`
# first (several people share one build tree; builds go through their own targets).
set(CMAKE_SKIP_INSTALL_ALL_DEPENDENCY TRUE)

set(GUSTGUARD_PROGRAMS gustguard-sim gustguard-plant gustguard-indi gustguard-nmpc gustguard-bound
    gustguard-logger gustguard-top gustguard-linkem gustguard-gustsensor)
if(TARGET gustguard-bridge)
  list(APPEND GUSTGUARD_PROGRAMS gustguard-bridge gustguard-export)
  # The bridge's page as the build copies it (services/bridge/copy_web.cmake): its files and
  # uPlot, served from P/share/gustguard/web.
  install(DIRECTORY ${CMAKE_BINARY_DIR}/share/gustguard/web DESTINATION
          ${CMAKE_INSTALL_DATADIR}/gustguard OPTIONAL)
endif()
# The data directories of deploy/ that a host running gustguard needs (deploy/'s other scripts
# build, test and format a checkout).
set(GUSTGUARD_DATA_DIRS launch params scenarios studies qos reference security tools experiments netem)
set(GUSTGUARD_DATADIR ${CMAKE_INSTALL_DATADIR}/gustguard)

# The build tree's share/gustguard: one link per installed entry, so that a file missing from
# the install rules is missing from the build tree's layout too (and a test finds it).
set(build_share ${CMAKE_BINARY_DIR}/share/gustguard)
file(MAKE_DIRECTORY ${build_share})
# launch.sh sources view/launch-view.sh; build/share/gustguard/view itself is a directory the
# view's setup (deploy/view/setup.sh) writes into, so only that file is linked.
file(MAKE_DIRECTORY ${build_share}/view)
foreach(entry launch.sh ${GUSTGUARD_DATA_DIRS} view/launch-view.sh)
  if(NOT IS_SYMLINK ${build_share}/${entry})
    file(CREATE_LINK ${CMAKE_SOURCE_DIR}/deploy/${entry} ${build_share}/${entry} SYMBOLIC)
  endif()
endforeach()

install(TARGETS ${GUSTGUARD_PROGRAMS} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(PROGRAMS deploy/launch.sh DESTINATION ${GUSTGUARD_DATADIR})
install(FILES deploy/view/launch-view.sh DESTINATION ${GUSTGUARD_DATADIR}/view OPTIONAL)
foreach(dir ${GUSTGUARD_DATA_DIRS})
  install(DIRECTORY deploy/${dir} DESTINATION ${GUSTGUARD_DATADIR} USE_SOURCE_PERMISSIONS
          PATTERN __pycache__ EXCLUDE PATTERN "*.pyc" EXCLUDE)
endforeach()

# What Debian's policy asks of a package's documentation directory.
set(GUSTGUARD_PACKAGE_CONTACT "gustguard maintainers <gustguard@example.org>" CACHE STRING
    "The Debian package's Maintainer (Name <address>)")
string(TIMESTAMP changelog_date "%a, %d %b %Y %H:%M:%S +0000" UTC)
set(doc_dir ${CMAKE_BINARY_DIR}/package-doc)
file(MAKE_DIRECTORY ${doc_dir})
configure_file(${CMAKE_SOURCE_DIR}/cmake/debian-changelog.in ${doc_dir}/changelog @ONLY)
execute_process(COMMAND gzip -9nf ${doc_dir}/changelog RESULT_VARIABLE gz_rc)
if(NOT gz_rc EQUAL 0)
  message(FATAL_ERROR "gzip ${doc_dir}/changelog failed (${gz_rc})")
endif()
install(FILES ${CMAKE_SOURCE_DIR}/cmake/copyright ${doc_dir}/changelog.gz
        DESTINATION ${CMAKE_INSTALL_DOCDIR})

# CPack: the Debian package (deploy/package.sh). Depends comes from dpkg-shlibdeps on the ELF
# programs; what the scripts run is not ELF and is named here: python3 (launch.sh's records),
# openssl (make-certs.sh), iproute2 (launch.sh's ss, ip netns). Recommended: the plots'
# matplotlib and numpy, sqlite3 to read log.db, fastdds-tools for a Discovery Server.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME gustguard)
set(CPACK_PACKAGE_VENDOR "gustguard")
set(CPACK_PACKAGE_CONTACT "${GUSTGUARD_PACKAGE_CONTACT}")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "gust load alleviation of a pitch-plunge wing: INDI with robust NMPC over DDS")
set(CPACK_PACKAGE_DESCRIPTION
    "The plant simulator, INDI, the robust NMPC worker (Ipopt), the bound\n\
monitor and the logger as Fast DDS services, their launcher and supervisor,\n\
the in-process runner, scenarios, parameter sets, QoS profiles and the DDS\n\
Security scripts.")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "python3, openssl, iproute2")
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "python3-matplotlib, python3-numpy, sqlite3, fastdds-tools")
include(CPack)
