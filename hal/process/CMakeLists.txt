# Pen processing common to every backend (host code: floats allowed).
add_library(furrow_hal_process STATIC process.cpp)
target_include_directories(furrow_hal_process PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(furrow_hal_process PUBLIC furrow_hal furrow_calib PRIVATE furrow_warnings)
