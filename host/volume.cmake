# `furrow volume` (host/cmd_volume.cpp) builds volumes with the scan module. Included after
# host.cmake (the folder's .cmake files are read in name order), so the furrow target exists.
if(TARGET furrow)
  target_link_libraries(furrow PRIVATE furrow_scan)
endif()
