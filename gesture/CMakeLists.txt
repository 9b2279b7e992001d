add_library(furrow_gesture STATIC gesture.cpp)
target_include_directories(furrow_gesture PUBLIC ${PROJECT_SOURCE_DIR})
# The pen sample types come with the recording library, the part of hal/ without device libraries.
target_link_libraries(furrow_gesture PUBLIC furrow_calib furrow_canvas furrow_hal_replay PRIVATE furrow_warnings)
