#include "engine/ode_runtime.h"

#include <dlfcn.h>
#include <ode/ode.h>

#include <mutex>
#include <stdexcept>

namespace {
// Same linear congruential generator as ODE's misc.cpp, one state per thread.
thread_local uint32_t tSolverSeed = 0;
}  // namespace

// Replacements for libode's definitions (declared in <ode/misc.h>). dRandInt and
// dRandReal inside libode call dRand through the PLT and so use these as well.
extern "C" {
unsigned long dRand() {
  tSolverSeed = static_cast<uint32_t>(1664525u * tSolverSeed + 1013904223u);
  return tSolverSeed;
}
unsigned long dRandGetSeed() { return tSolverSeed; }
void dRandSetSeed(unsigned long s) { tSolverSeed = static_cast<uint32_t>(s); }
}

namespace sparring {

uint32_t solverSeed() { return tSolverSeed; }
void setSolverSeed(uint32_t seed) { tSolverSeed = seed; }

static void checkInterposition() {
  // The dynamic linker resolves libode's own calls to whichever dRand it finds first
  // in the global scope; that must be ours.
  void* resolved = dlsym(RTLD_DEFAULT, "dRand");
  if (resolved != reinterpret_cast<void*>(&dRand))
    throw std::runtime_error(
        "ODE's dRand is not replaced by the engine's per-thread version; concurrent physics would not be "
        "deterministic (is libode linked statically, or the executable built without the engine's link options?)");
}

void ensureOdeReady() {
  static std::once_flag once;
  std::call_once(once, [] {
    checkInterposition();
    if (!dInitODE2(0)) throw std::runtime_error("dInitODE2 failed");
  });
  thread_local bool threadReady = false;
  if (!threadReady) {
    if (!dAllocateODEDataForThread(dAllocateMaskAll)) throw std::runtime_error("dAllocateODEDataForThread failed");
    threadReady = true;
  }
}

}  // namespace sparring
