# deploy/ without a cluster: manifests parse, flags exist (check_deploy.py); and the install
# tree and the .deb (install_test.sh).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME deploy.manifests_and_flags
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_deploy.py
          ${CMAKE_SOURCE_DIR} $<TARGET_FILE_DIR:evo-master>)
add_test(NAME deploy.install_and_deb
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${CMAKE_BINARY_DIR})
set_tests_properties(deploy.install_and_deb PROPERTIES TIMEOUT 300)
