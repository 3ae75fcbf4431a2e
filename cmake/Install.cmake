# `cmake --install` and `cpack -G DEB`: the three programs in bin/, the robot models where the
# programs look for them (share/simloid-evo/models, relative to bin/: common/setup_loader.h),
# the shipped setups and gait, the systemd units, and the documents.
# The package is simloid-evo (the CMake project name has an underscore).
set(CMAKE_INSTALL_DOCDIR share/doc/simloid-evo)
include(GNUInstallDirs)
set(SIMLOID_SHARE ${CMAKE_INSTALL_DATADIR}/simloid-evo)
install(TARGETS evo-master evo-worker evo-ctl RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${CMAKE_SOURCE_DIR}/worker/models/ DESTINATION ${SIMLOID_SHARE}/models
  FILES_MATCHING PATTERN "*.urdf" PATTERN "tools" EXCLUDE)
install(DIRECTORY ${CMAKE_SOURCE_DIR}/deploy/setups ${CMAKE_SOURCE_DIR}/deploy/gaits
  DESTINATION ${SIMLOID_SHARE} PATTERN "*.py" EXCLUDE)
# PREFIX/lib/systemd/system (/usr/lib/systemd/system for the .deb), not the prefix's lib64.
install(FILES ${CMAKE_SOURCE_DIR}/deploy/systemd/evo-master.service
              ${CMAKE_SOURCE_DIR}/deploy/systemd/evo-worker@.service
  DESTINATION lib/systemd/system)
install(DIRECTORY ${CMAKE_SOURCE_DIR}/deploy/slurm ${CMAKE_SOURCE_DIR}/deploy/k8s
  DESTINATION ${CMAKE_INSTALL_DOCDIR}/examples USE_SOURCE_PERMISSIONS)
install(FILES ${CMAKE_SOURCE_DIR}/README.md ${CMAKE_SOURCE_DIR}/proto/PROTOCOL.md
              ${CMAKE_SOURCE_DIR}/master/store/SCHEMA.md
  DESTINATION ${CMAKE_INSTALL_DOCDIR})
# The guide beside the README, so the README's docs/ links resolve in the installed copy too.
install(DIRECTORY ${CMAKE_SOURCE_DIR}/docs DESTINATION ${CMAKE_INSTALL_DOCDIR})

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME simloid-evo)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_CONTACT "Simloid Evo maintainers <simloid-evo@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
  "Evolution of walking gaits for a simulated Bioloid humanoid: evo-master, evo-worker, evo-ctl")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
# The run-time libraries (libzmq5, libprotobuf32, libode8, ...) from the binaries themselves.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
include(CPack)
