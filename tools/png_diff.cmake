# furrow-png-diff compares two pictures pixel by pixel (how far a change moved a picture).
add_executable(furrow-png-diff ${CMAKE_CURRENT_LIST_DIR}/png_diff.cpp)
target_link_libraries(furrow-png-diff PRIVATE PNG::PNG furrow_warnings)
