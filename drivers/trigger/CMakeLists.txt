# The plugin gyrocal-trigger.so: the `host-trigger` factory. The HostTrigger itself is in
# drivers/api, since a station without a trigger gets one from the host (docs/devices.md "Trigger
# contract").
gyrocal_add_plugin(trigger SOURCES src/plugin.cpp LIBS gyrocal::api)
