// Must not link as a board image: it references the heap (see the no_heap guard).
#include <cstdlib>

void* volatile canary_ptr;

int main() {
  canary_ptr = std::malloc(16);
  return canary_ptr == nullptr ? 1 : 0;
}
