#pragma once
// Membership of an MPI job (mpirun -np K sparring-lab ...). A process started by an
// MPI launcher joins the job; one started alone touches nothing of MPI, so the lab
// works without mpirun (or without MPI built in) exactly as before.
#include <memory>
#include <stdexcept>

#include "controllers/learning/communicator.h"

namespace sparring {

// The rank count an MPI launcher gave this process in its environment (Open MPI,
// MPICH/Hydra, PMIx), or 0 when it was not started by one. Needs no MPI library.
int launcherRankCount();

// A failure a rank reports after the job's last collective: the other ranks are not
// waiting for it, so the job ends normally (not by MPI_Abort) with this rank's error.
struct JobFinishedError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class MpiJob {
 public:
  // Joins the job when launched by mpirun, else returns null. Throws when launched by
  // one but this build has no MPI (sparring_mpi is then a stub).
  static std::unique_ptr<MpiJob> joinIfLaunched(int& argc, char**& argv);
  ~MpiJob();  // MPI_Finalize
  Communicator& world();
  // Ends every rank of the job (after a failure on this one: the others would wait
  // for it in a collective forever).
  [[noreturn]] void abort(int code);
  static bool available();  // built with MPI

 private:
  MpiJob() = default;
  std::unique_ptr<Communicator> world_;
};

}  // namespace sparring
