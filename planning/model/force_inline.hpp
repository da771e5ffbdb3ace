#pragma once
// BC_FORCE_INLINE: inline a hot function into its caller even where the compiler's size heuristics
// would not (GCC and clang); elsewhere a plain inline. For the functions whose call costs measurably
// on a hot path: the particles' batch step (balloon_model.cpp), which must take on the instruction
// set of each kernel it is inlined into, and the backward pass's node update (ilqr_impl.hpp).
#if defined(__GNUC__) || defined(__clang__)
#define BC_FORCE_INLINE __attribute__((always_inline)) inline
#else
#define BC_FORCE_INLINE inline
#endif
