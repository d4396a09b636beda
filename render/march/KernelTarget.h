// Code generation for one instruction set from here to
// FOVEA_KERNEL_TARGET_END: GCC takes a target for the rest of the file,
// clang an attribute on every function in between. Everything else the
// kernel's headers include must come before, so that no inline function
// outside the march is compiled for the target here (the linker could then
// keep that copy for every caller). No #pragma once: a kernel file
// includes it where the switch begins.
#include "EmptySpaceMap.h"
#include "MinMaxBlocks.h"
#include "Preintegration.h"
#include "RayMarch.h"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <immintrin.h>

#define FOVEA_PRAGMA(x) _Pragma(#x)
#if defined(__clang__)
#define FOVEA_KERNEL_TARGET_BEGIN(isa)                                                             \
    FOVEA_PRAGMA(clang attribute push(__attribute__((target(isa))), apply_to = function))
#define FOVEA_KERNEL_TARGET_END() FOVEA_PRAGMA(clang attribute pop)
#else
// GCC 12's own AVX-512 headers start some intrinsics from an undefined
// register ("__Y = __Y"), which its flow analysis reports as uninitialised;
// unoptimised, some of its intrinsics are macros that cast masks to signed
// types. (The scalar file compiles the march with every warning.)
#define FOVEA_KERNEL_TARGET_BEGIN(isa)                                                             \
    FOVEA_PRAGMA(GCC push_options)                                                                 \
    FOVEA_PRAGMA(GCC target(isa))                                                                  \
    FOVEA_PRAGMA(GCC diagnostic push)                                                              \
    FOVEA_PRAGMA(GCC diagnostic ignored "-Wuninitialized")                                         \
    FOVEA_PRAGMA(GCC diagnostic ignored "-Wmaybe-uninitialized")                                   \
    FOVEA_PRAGMA(GCC diagnostic ignored "-Wsign-conversion")
#define FOVEA_KERNEL_TARGET_END() FOVEA_PRAGMA(GCC diagnostic pop) FOVEA_PRAGMA(GCC pop_options)
#endif
