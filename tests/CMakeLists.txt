include(Catch)
# Tests run two at a time on two cores; each gets one OpenMP thread unless it sets its own.
set(GRANSOL_TEST_ENV "OMP_NUM_THREADS=1;OMP_WAIT_POLICY=PASSIVE")
add_executable(test_dem test_main.cpp test_collisions.cpp test_incline.cpp test_energy_neighbors.cpp test_insertion.cpp)
target_link_libraries(test_dem PRIVATE gransol_dem Catch2::Catch2)
catch_discover_tests(test_dem PROPERTIES ENVIRONMENT "${GRANSOL_TEST_ENV}")
add_executable(test_materials test_main.cpp test_materials.cpp)
target_link_libraries(test_materials PRIVATE gransol_materials Catch2::Catch2)
catch_discover_tests(test_materials PROPERTIES ENVIRONMENT "${GRANSOL_TEST_ENV}")
