# Reading and writing files on the host: one reader with a size limit, one atomic writer.
add_library(furrow_files STATIC files.cpp output.cpp)
target_include_directories(furrow_files PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(furrow_files PRIVATE furrow_warnings)
