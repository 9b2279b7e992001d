add_library(furrow_calib STATIC calib.cpp)
target_include_directories(furrow_calib PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_options(furrow_calib PRIVATE ${FURROW_DEVICE_FLAGS})
target_link_libraries(furrow_calib PUBLIC furrow_fixed PRIVATE furrow_warnings)
