gyrocal_add_test(sim_physics_test LABEL unit
    SOURCES
        environment_model_test.cpp
        gyro_model_test.cpp
        gyro_noise_test.cpp
        run_scoped_test.cpp
        sim_station_test.cpp
        turntable_model_test.cpp
    LIBS gyrocal::sim_physics)

# The in-process sim devices on a SimStation of their own (no plugin, no station file).
gyrocal_add_test(sim_devices_test LABEL unit
    SOURCES sim_devices_test.cpp
    LIBS gyrocal::sim_devices)

# The capture format of record and replay (sim/capture).
gyrocal_add_test(sim_capture_test LABEL unit
    SOURCES capture_test.cpp
    LIBS gyrocal::sim_capture)

# The simulator's link table (sim/links), against the shipped station file and the committed
# captures.
gyrocal_add_test(sim_links_test LABEL unit
    SOURCES links_test.cpp
    LIBS gyrocal::sim_links gyrocal::api)
