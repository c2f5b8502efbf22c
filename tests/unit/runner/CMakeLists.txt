# The runner library's pure parts: the one device lifecycle (issue 29 item 2).
gyrocal_add_test(runner_lifecycle_test LABEL unit
    SOURCES device_lifecycle_test.cpp
    LIBS gyrocal::runner)
# Whether a followed narrow counter could have wrapped unseen, on hand-made samples.
gyrocal_add_test(runner_counter_follow_test LABEL unit
    SOURCES counter_follow_test.cpp
    LIBS gyrocal::runner)
