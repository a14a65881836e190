#include "controllers/learning/mpi_job.h"

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>
#include <unistd.h>

#ifdef SPARRING_HAVE_MPI
#include <mpi.h>
#endif

namespace sparring {

int launcherRankCount() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE"})
    if (const char* v = std::getenv(name)) return std::max(1, std::atoi(v));
  return std::getenv("PMIX_RANK") ? 1 : 0;
}

#ifdef SPARRING_HAVE_MPI
namespace {

void check(int code, const char* what) {
  if (code == MPI_SUCCESS) return;
  char text[MPI_MAX_ERROR_STRING];
  int length = 0;
  MPI_Error_string(code, text, &length);
  throw std::runtime_error(std::string(what) + " failed: " + std::string(text, length));
}

class MpiWorld final : public Communicator {
 public:
  MpiWorld() {
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
  }
  int rank() const override { return rank_; }
  int size() const override { return size_; }
  void sum(double* data, long n) override {
    if (size_ > 1) check(MPI_Allreduce(MPI_IN_PLACE, data, int(n), MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD), "MPI_Allreduce");
  }
  void gather(const double* data, long n, double* out) override {
    check(MPI_Allgather(data, int(n), MPI_DOUBLE, out, int(n), MPI_DOUBLE, MPI_COMM_WORLD), "MPI_Allgather");
  }
  void broadcast(double* data, long n) override {
    if (size_ > 1) check(MPI_Bcast(data, int(n), MPI_DOUBLE, 0, MPI_COMM_WORLD), "MPI_Bcast");
  }
  void broadcast(std::string& text) override {
    if (size_ == 1) return;
    long length = static_cast<long>(text.size());
    check(MPI_Bcast(&length, 1, MPI_LONG, 0, MPI_COMM_WORLD), "MPI_Bcast");
    text.resize(length);
    check(MPI_Bcast(text.data(), int(length), MPI_CHAR, 0, MPI_COMM_WORLD), "MPI_Bcast");
  }

 private:
  int rank_ = 0, size_ = 1;
};

int jobRank = 0, jobSize = 1;
volatile std::sig_atomic_t jobDone = 0;  // every rank reached the end: a SIGTERM now is only mpirun's cleanup

// mpirun ends the other ranks with SIGTERM when one dies: say so, in one line each.
extern "C" void onTerminate(int) {
  if (jobDone) _exit(0);  // a rank that reported a failure after the last collective exited first: nothing was lost
  char line[200];
  const int n = std::snprintf(line, sizeof line,
                              "sparring-lab: rank %d of %d: stopped: the MPI job is ending (a rank failed or mpirun was "
                              "interrupted); a training run continues with --resume from its last checkpoint\n",
                              jobRank, jobSize);
  if (n > 0) (void)!write(STDERR_FILENO, line, std::min<size_t>(n, sizeof line - 1));
  _exit(143);
}

}  // namespace

bool MpiJob::available() { return true; }

std::unique_ptr<MpiJob> MpiJob::joinIfLaunched(int& argc, char**& argv) {
  if (launcherRankCount() == 0) return nullptr;
  check(MPI_Init(&argc, &argv), "MPI_Init");
  MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);  // errors become exceptions with a message
  std::unique_ptr<MpiJob> job(new MpiJob);
  job->world_ = std::make_unique<MpiWorld>();
  jobRank = job->world_->rank(), jobSize = job->world_->size();
  std::signal(SIGTERM, onTerminate);
  return job;
}

MpiJob::~MpiJob() {
  // The ranks leave together: one that exits with a failure code (JobFinishedError) must
  // not make mpirun end another that is still on its way out.
  MPI_Barrier(MPI_COMM_WORLD);
  jobDone = 1;
  MPI_Finalize();
}

void MpiJob::abort(int code) {
  std::fflush(nullptr);
  MPI_Abort(MPI_COMM_WORLD, code);
  std::_Exit(code);
}

#else

bool MpiJob::available() { return false; }

std::unique_ptr<MpiJob> MpiJob::joinIfLaunched(int&, char**&) {
  if (launcherRankCount() > 1)
    throw std::runtime_error("started by mpirun with " + std::to_string(launcherRankCount()) +
                             " ranks, but this build has no MPI (install libopenmpi-dev and rebuild); run it without mpirun");
  return nullptr;
}

MpiJob::~MpiJob() = default;

void MpiJob::abort(int code) { std::_Exit(code); }

#endif

Communicator& MpiJob::world() { return *world_; }

}  // namespace sparring
