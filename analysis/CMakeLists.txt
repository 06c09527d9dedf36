# analysis/: observations (reader), observables computed from a run directory, and the gap
# statistics of `gransol diagnose`. Depends on dem/ (Vec3) and io/ (HDF5) only.
add_library(gransol_analysis observations.cpp observables.cpp gap.cpp mass_flow.cpp)
target_include_directories(gransol_analysis PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(gransol_analysis PUBLIC gransol_io gransol_dem)
