file(GLOB furrow_tool_lists ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(f IN LISTS furrow_tool_lists)
  include(${f})
endforeach()
