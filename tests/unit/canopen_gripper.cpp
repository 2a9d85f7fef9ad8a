/// placeholder (scenarios follow)
#include <lieact_test/test.hpp>
