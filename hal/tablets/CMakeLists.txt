# Known tablets read from data files (data/tablets): names, mode switches, quirks.
add_library(furrow_hal_tablets STATIC tablets.cpp)
target_include_directories(furrow_hal_tablets PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(furrow_hal_tablets PRIVATE FURROW_TABLETS_DIR_DEFAULT="${PROJECT_SOURCE_DIR}/data/tablets")
target_link_libraries(furrow_hal_tablets PUBLIC furrow_hal PRIVATE furrow_hal_process furrow_files furrow_warnings)
