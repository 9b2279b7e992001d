# Pen input: the source interface and one folder per backend.
add_library(furrow_hal STATIC hal.cpp replay/replay.cpp)
target_include_directories(furrow_hal PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(furrow_hal PRIVATE furrow_warnings)
