# The results database: SQLite layer, migrator, store (leases, ingest) and its reliability under crashes,
# full disks and concurrent runners. Plain C++ on db/ only: no LAMMPS, no runout binary.
add_executable(test_db test_sqlite_migrate.cpp test_store_leases.cpp test_store_ingest.cpp test_reliability.cpp
                       test_snapshot_storage.cpp)
target_link_libraries(test_db PRIVATE runout_db GTest::gtest GTest::gtest_main)
target_include_directories(test_db PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
gtest_discover_tests(test_db PROPERTIES LABELS quick DISCOVERY_TIMEOUT 60)

# `runout status|show` run as a user would: the built binary on a database written through the store.
add_executable(test_db_cli test_db_cli.cpp)
target_link_libraries(test_db_cli PRIVATE runout_db GTest::gtest GTest::gtest_main)
target_include_directories(test_db_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(test_db_cli PRIVATE RUNOUT_EXE="$<TARGET_FILE:runout>")
add_dependencies(test_db_cli runout)
gtest_discover_tests(test_db_cli PROPERTIES LABELS quick DISCOVERY_TIMEOUT 60)

# Export files (`runout export|import`): the round trip through the store and the binary. The real run ids
# are SHA-256 of the canonical case, so the identity code is compiled in (it has no LAMMPS dependency).
add_executable(test_exchange test_exchange.cpp ${PROJECT_SOURCE_DIR}/case/case_identity.cpp)
target_link_libraries(test_exchange PRIVATE runout_db GTest::gtest GTest::gtest_main)
target_include_directories(test_exchange PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(test_exchange PRIVATE RUNOUT_EXE="$<TARGET_FILE:runout>")
add_dependencies(test_exchange runout)
gtest_discover_tests(test_exchange PROPERTIES LABELS quick DISCOVERY_TIMEOUT 60)

# A database archived in a read-only directory: the read-only commands open it immutable (issue 19). The
# binary runs as an unprivileged user (setpriv) when the tests run as root.
add_executable(test_readonly_archive test_readonly_archive.cpp)
target_link_libraries(test_readonly_archive PRIVATE runout_db GTest::gtest GTest::gtest_main)
target_include_directories(test_readonly_archive PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(test_readonly_archive PRIVATE RUNOUT_EXE="$<TARGET_FILE:runout>")
add_dependencies(test_readonly_archive runout)
gtest_discover_tests(test_readonly_archive PROPERTIES LABELS quick DISCOVERY_TIMEOUT 60)
