# The research tools' own tests (experiments/tools/tests), run by `make test` beside the product's.
find_program(LAKEWATCH_NODE node REQUIRED)
# The snapshot-selection table of experiments/tools/select-snapshots (no browser).
add_test(NAME Experiments.SelectSnapshots
         COMMAND ${LAKEWATCH_NODE} --test ${CMAKE_CURRENT_SOURCE_DIR}/tools/tests/select_snapshots.test.mjs)
# The seed-spread tables of experiments/tools/seed-spread (no browser).
add_test(NAME Experiments.SeedSpread
         COMMAND ${LAKEWATCH_NODE} --test ${CMAKE_CURRENT_SOURCE_DIR}/tools/tests/seed_spread.test.mjs)
