# The daemon's alerts: the rate limit in virtual time, the section's errors, and delivery to a
# command and to a receiver on 127.0.0.1.
gyrocal_add_test(alerts_test LABEL unit
    SOURCES debouncer_test.cpp config_test.cpp delivery_test.cpp
    LIBS gyrocal::alerts gyrocal::api yaml-cpp Threads::Threads)
set_source_files_properties(delivery_test.cpp PROPERTIES COMPILE_OPTIONS "-Wno-null-dereference")
