# coupling/: ties thermal/ to dem/ (knows both) and refreshes contact properties from materials/.
add_library(gransol_coupling thermal_coupling.cpp)
target_include_directories(gransol_coupling PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(gransol_coupling PUBLIC gransol_dem gransol_thermal gransol_materials)
