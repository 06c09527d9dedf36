# thermal/: heat-transfer resistances and the per-particle thermal solvers. Knows nothing of dem/.
add_library(gransol_thermal heat_paths.cpp network.cpp drop_model.cpp)
target_include_directories(gransol_thermal PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(gransol_thermal PUBLIC gransol_materials SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared SUNDIALS::sunlinsolklu_shared SUNDIALS::sunmatrixsparse_shared Eigen3::Eigen)
