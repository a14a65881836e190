#pragma once
// Process- and thread-level ODE set-up, and the solver RNG that makes concurrent
// worlds deterministic.
//
// ODE's QuickStep reorders constraint rows with dRandInt(), which draws from one
// process-wide seed: two worlds stepping on two threads race on it, and the seed is
// hidden state that capture/restore would miss. libode calls dRand through its PLT,
// so this engine defines dRand/dRandGetSeed/dRandSetSeed itself with a thread_local
// seed (ELF symbol interposition), and every World loads its own seed into that
// thread-local before a step and stores it back after. The seed is thus part of the
// world's captured state, and worlds on different threads never share it.
#include <cstdint>

namespace sparring {

// Idempotent and thread-safe: dInitODE2 once per process, ODE's per-thread
// collision data once per calling thread. Throws if the RNG interposition is not
// in effect (e.g. libode linked statically), since determinism would be lost.
void ensureOdeReady();

// The calling thread's solver seed (what QuickStep will draw from next).
uint32_t solverSeed();
void setSolverSeed(uint32_t seed);

}  // namespace sparring
