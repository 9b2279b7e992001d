file(GLOB furrow_host_lists ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(f IN LISTS furrow_host_lists)
  include(${f})
endforeach()
