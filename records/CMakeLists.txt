# The laboratory's records across stations (issue 26; docs/records.md): the registers over the
# PostgreSQL archive (registers/, libpqxx) and their read-only page (page/, served by
# gyrocal-archive). Neither is linked by gyrocald.
add_subdirectory(registers)
add_subdirectory(page)
