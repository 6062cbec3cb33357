// The single Catch2 main of record_tests.
#define CATCH_CONFIG_MAIN
#include <catch2/catch.hpp>
