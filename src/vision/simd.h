#pragma once
//! @file simd.h
//! @brief Which vector instructions the vision code uses (internal to src/vision). SSE2 where
//! the compiler targets it (every x86-64) unless CLN_FORCE_SCALAR is defined (the CMake option
//! CLN_FORCE_SCALAR, and the scalar variant of the vision library the tests also run); otherwise
//! the portable scalar code, which computes the same results (ARM robot computers).

#if defined(__SSE2__) && !defined(CLN_FORCE_SCALAR)
#define CLN_VISION_SSE2 1
#include <emmintrin.h>
#else
#define CLN_VISION_SSE2 0
#endif
