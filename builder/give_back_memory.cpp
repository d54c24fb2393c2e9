// builder/give_back_memory.h: glibc's malloc_trim; nothing elsewhere.
#include "builder/give_back_memory.h"

#include <cstdlib>  // defines __GLIBC__ where glibc is the C library

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace kdt::builder {

void give_back_free_memory() {
#if defined(__GLIBC__)
  malloc_trim(0);
#endif
}

}  // namespace kdt::builder
