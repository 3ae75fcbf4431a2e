# Components are added as they exist so parallel work on them never breaks the build.
foreach(component sim controllers tasks episode net)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${component}/CMakeLists.txt)
    add_subdirectory(${component})
  endif()
endforeach()
add_subdirectory(cli)
