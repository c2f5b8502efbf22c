gyrocal_add_test(sim_physics_test LABEL unit
    SOURCES
        environment_model_test.cpp
        gyro_model_test.cpp
        run_scoped_test.cpp
        sim_station_test.cpp
        turntable_model_test.cpp
    LIBS gyrocal::sim_physics)
