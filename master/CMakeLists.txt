if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/sources.cmake)
  include(${CMAKE_CURRENT_SOURCE_DIR}/sources.cmake)
endif()
