# app/: case files, the run driver and the gransol command-line program. Knows every module.
add_library(gransol_app case.cpp checked_toml.cpp simulation.cpp bench.cpp materials_cmd.cpp diagnose_cmd.cpp effects.cpp)
target_include_directories(gransol_app PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(gransol_app PUBLIC gransol_dem gransol_io gransol_coupling gransol_analysis Eigen3::Eigen SUNDIALS::cvode_shared)
target_compile_definitions(gransol_app PUBLIC GRANSOL_GIT_REV="${GRANSOL_GIT_REV}" GRANSOL_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_executable(gransol main.cpp)
target_link_libraries(gransol PRIVATE gransol_app)
set_target_properties(gransol PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
