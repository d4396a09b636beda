// Force-included in the fuzz preset only (clang). Debian's ITK 5.2 was
// configured with GCC, and its generated itk_compiler_detection.h knows GCC
// alone ("#error Unsupported compiler" for clang). Its feature flags for GCC
// 12 hold for clang 14 in C++20 too, so the detection runs once here as if
// for GCC 12; the include guard then keeps ITK's own include from redoing it.
#pragma once
#if defined(__clang__) && __has_include(<itk_compiler_detection.h>)
#pragma push_macro("__clang__")
#pragma push_macro("__GNUC__")
#pragma push_macro("__GNUC_MINOR__")
#pragma clang diagnostic push
#pragma clang diagnostic ignored "-Wbuiltin-macro-redefined"
#undef __clang__
#undef __GNUC__
#undef __GNUC_MINOR__
#define __GNUC__ 12
#define __GNUC_MINOR__ 2
#include <itk_compiler_detection.h>
#pragma clang diagnostic pop
#pragma pop_macro("__GNUC_MINOR__")
#pragma pop_macro("__GNUC__")
#pragma pop_macro("__clang__")
#endif
