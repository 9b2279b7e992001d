# Importers for evemu, hid-recorder and libinput record files: pure code, always built.
add_library(furrow_hal_import STATIC import.cpp libinput_record.cpp tablet_modes.cpp yaml.cpp)
target_include_directories(furrow_hal_import PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(furrow_hal_import PUBLIC furrow_hal_evdev furrow_hal_hid furrow_hal_tablets furrow_hal_replay PRIVATE furrow_files furrow_warnings)
