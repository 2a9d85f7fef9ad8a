# Seeded property suites (every angle zone, fixed seeds printed), on the host and on every board.
lieact_add_suite(test_lie_properties NO_SANITIZE SOURCES lie_properties.cpp lie_properties_other.cpp TIMEOUT 900)
