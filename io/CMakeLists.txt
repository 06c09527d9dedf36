# io/: HDF5 helpers (snapshots, checkpoints, time series). Depends on dem/ for the Vec3 type only.
add_library(gransol_io hdf5_io.cpp)
target_include_directories(gransol_io PUBLIC ${CMAKE_SOURCE_DIR} ${HDF5_INCLUDE_DIRS})
target_link_libraries(gransol_io PUBLIC ${HDF5_C_LIBRARIES} gransol_dem)
