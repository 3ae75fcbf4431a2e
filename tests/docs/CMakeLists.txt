# The user documentation: README.md stays short, and every relative link and image in README.md
# and docs/ resolves inside the repository (check_links.py). No build target is needed.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME docs.links
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_links.py ${CMAKE_SOURCE_DIR})
