# Clause 7 formulas and the Appendix A uncertainty budget: pure functions, no I/O.
add_library(gyrocal_metrology
    src/allan.cpp
    src/allan_chi2.cpp
    src/allan_csv.cpp
    src/appendix_a.cpp
    src/conformity.cpp
    src/consistency.cpp
    src/earth_rate.cpp
    src/item_uncertainty.cpp
    src/monte_carlo.cpp
    src/position_deviation.cpp
    src/rounding.cpp
    src/scale_factor.cpp
    src/statistics.cpp
    src/student_t.cpp
    src/tilt_model.cpp
    src/uncertainty.cpp
    src/zero_stability.cpp)
add_library(gyrocal::metrology ALIAS gyrocal_metrology)
target_include_directories(gyrocal_metrology PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(gyrocal_metrology PUBLIC gyrocal::base PRIVATE gyrocal_warnings)
