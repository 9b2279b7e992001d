find_package(cmocka CONFIG REQUIRED)
# Debian's cmocka 1.1 config sets only CMOCKA_INCLUDE_DIR/CMOCKA_LIBRARIES, no imported target.
if(NOT TARGET cmocka::cmocka)
  add_library(cmocka::cmocka INTERFACE IMPORTED)
  target_include_directories(cmocka::cmocka INTERFACE ${CMOCKA_INCLUDE_DIR})
  target_link_libraries(cmocka::cmocka INTERFACE ${CMOCKA_LIBRARIES})
endif()

set(FURROW_SHARED_DATA "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH "The shared real-data folder")
get_filename_component(FURROW_SHARED_DATA "${FURROW_SHARED_DATA}" ABSOLUTE)

# furrow_test(NAME LIBS...): tests/NAME.cpp as a CMocka test under CTest.
function(furrow_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN} cmocka::cmocka furrow_warnings)
  target_compile_definitions(${name} PRIVATE
    FURROW_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    FURROW_SHARED_DATA="${FURROW_SHARED_DATA}"
    FURROW_BINARY_DIR="${PROJECT_BINARY_DIR}")
  add_test(NAME ${name} COMMAND ${name})
  # A hang fails its test instead of holding up the whole run.
  set_tests_properties(${name} PROPERTIES ENVIRONMENT "CMOCKA_MESSAGE_OUTPUT=stdout" TIMEOUT 600)
endfunction()

# Each area adds its tests in its own file so work on one area does not touch another's.
file(GLOB furrow_test_lists ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(f IN LISTS furrow_test_lists)
  include(${f})
endforeach()
