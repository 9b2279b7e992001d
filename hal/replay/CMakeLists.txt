# The project's pen recording (.fpen): reader, writer and the replay source.
add_library(furrow_hal_replay STATIC replay.cpp)
target_link_libraries(furrow_hal_replay PUBLIC furrow_hal furrow_files PRIVATE furrow_warnings)
