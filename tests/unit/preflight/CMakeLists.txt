# The checks before a night (issue 24 item 5): the pure rules on values worked out by hand,
# and the history file's round trip and bound.
gyrocal_add_test(preflight_test LABEL unit
    SOURCES checks_test.cpp history_test.cpp
    LIBS gyrocal::preflight)
