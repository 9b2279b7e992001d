# The portable core. Each module is its own library so a module can be built and tested alone;
# furrow_device links them all.
function(furrow_device_module name)
  add_library(furrow_${name} STATIC ${ARGN})
  target_include_directories(furrow_${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_compile_options(furrow_${name} PRIVATE ${FURROW_DEVICE_FLAGS})
  target_link_libraries(furrow_${name} PRIVATE furrow_warnings)
endfunction()

furrow_device_module(fixed fixed/fixed.cpp)
furrow_device_module(volume volume/volume.cpp volume/fvol.cpp volume/seashell.cpp volume/locator.cpp)
target_link_libraries(furrow_volume PUBLIC furrow_fixed)
furrow_device_module(render render/render.cpp)
target_link_libraries(furrow_render PUBLIC furrow_volume)
furrow_device_module(ink ink/ink.cpp)
target_link_libraries(furrow_ink PUBLIC furrow_fixed)
furrow_device_module(canvas canvas/canvas.cpp)
target_link_libraries(furrow_canvas PUBLIC furrow_render furrow_ink)

add_library(furrow_device INTERFACE)
target_link_libraries(furrow_device INTERFACE furrow_canvas)
