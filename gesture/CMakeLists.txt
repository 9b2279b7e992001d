add_library(furrow_gesture STATIC gesture.cpp)
target_include_directories(furrow_gesture PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(furrow_gesture PUBLIC furrow_calib furrow_canvas furrow_hal PRIVATE furrow_warnings)
