// Pre-included (-include) in clang builds (CMake/LightFieldDRRStandalone.cmake): Debian's ITK 5.2 generated
// its compiler-detection header for GCC alone and stops with "Unsupported compiler" under clang. Clang 14 has every C++17 feature that
// header asks GCC 12 about, so it is read once with clang seen as GCC 12.2, and then never again (its guard).
#pragma push_macro("__clang__")
#pragma push_macro("__GNUC__")
#pragma push_macro("__GNUC_MINOR__")
#undef __clang__
#undef __GNUC__
#undef __GNUC_MINOR__
#define __GNUC__ 12
#define __GNUC_MINOR__ 2
#include "itk_compiler_detection.h"
#pragma pop_macro("__GNUC_MINOR__")
#pragma pop_macro("__GNUC__")
#pragma pop_macro("__clang__")
