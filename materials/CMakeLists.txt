# materials/: tables of temperature-dependent properties and their interpolation. Depends on nothing else in gransol.
add_library(gransol_materials interpolation.cpp library.cpp air.cpp toml_text.cpp)
target_include_directories(gransol_materials PUBLIC ${CMAKE_SOURCE_DIR})
target_compile_definitions(gransol_materials PUBLIC GRANSOL_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
