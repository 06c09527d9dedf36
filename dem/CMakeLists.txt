# dem/: particles, contact laws, walls, neighbour lists, the DEM driver. Depends on materials/ (for
# the uniform property tables) and nothing else; it knows nothing of thermal/.
add_library(gransol_dem particles.cpp walls.cpp system.cpp insertion.cpp balanced_split.cpp)
target_include_directories(gransol_dem PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(gransol_dem PUBLIC gransol_materials OpenMP::OpenMP_CXX)
