gyrocal_add_test(metrology_test LABEL unit
    SOURCES
        statistics_test.cpp
        scale_factor_test.cpp
        earth_rate_test.cpp
        zero_stability_test.cpp
        position_deviation_test.cpp
        consistency_test.cpp
        uncertainty_test.cpp
        rounding_test.cpp
        tilt_model_test.cpp
        appendix_a_test.cpp
        monte_carlo_test.cpp
        conformity_test.cpp
        item_uncertainty_test.cpp
        allan_test.cpp
        allan_csv_test.cpp
    LIBS gyrocal::metrology)
