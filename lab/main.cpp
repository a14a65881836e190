// sparring-lab: offline training and analysis (the movement-optimization lab).
#include <CLI/CLI.hpp>
#include <cstdio>

#include "controllers/learning/mpi_job.h"
#include "engine/scene_def.h"
#include "cli/cli_main.h"
#include "lab/gait.h"
#include "lab/self_imitate.h"
#include "lab/tools.h"
#include "lab/train.h"
#include "cli/shared_options.h"

int main(int argc, char** argv) {
  // Started by mpirun: this process is one rank of a job (train and grid share the work).
  std::unique_ptr<sparring::MpiJob> job;
  try {
    job = sparring::MpiJob::joinIfLaunched(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sparring-lab: error: %s\n", e.what());
    return 1;
  }
  sparring::Communicator& comm = job ? job->world() : sparring::singleProcess();
  CLI::App app{"sparring-lab: train and analyse neural policies on Sparring's engine (PPO, PPO-CMA) and find gaits (FDI-MCTS), look at optimization landscapes"};
  app.footer("Under mpirun -np K: train is data-parallel (PPO; --envs a multiple of K), grid spreads its runs over the ranks, gait runs K searches (seeds seed..seed+K-1), explore shares its episodes; the other commands run as one process.");
  app.require_subcommand(1);
  static std::string assets = sparring::assetDir();
  sparring::cli::addAssets(app, assets);
  sparring::lab::addTrainCommand(app, assets, comm);
  sparring::lab::addGridCommand(app, assets, comm);
  sparring::lab::addRolloutCommand(app, assets);
  sparring::lab::addPlotCommand(app);
  sparring::lab::addGaitCommand(app, assets, comm);
  sparring::lab::addLandscapeCommand(app, assets);
  sparring::lab::addExploreCommand(app, assets, comm);
  sparring::lab::addLlcCommand(app, assets);
  sparring::lab::addHlcCommand(app, assets);
  sparring::lab::addSelfImitateCommand(app, assets);
  sparring::lab::addCycleCommand(app, assets);
  sparring::lab::addWalkCommand(app, assets);
  for (CLI::App* command : app.get_subcommands({}))
    if (command->get_name() != "train" && command->get_name() != "grid" && command->get_name() != "gait" &&
        command->get_name() != "explore")
      command->preparse_callback([&comm, name = command->get_name()](size_t) {
        if (comm.size() > 1)
          throw std::invalid_argument(name + " runs as one process: start it without mpirun (train, grid, gait and explore can run as an MPI job)");
      });
  bool othersDone = false;
  const int code = sparring::runCommandLine(app, "sparring-lab", [&] {
    try {
      app.parse(argc, argv);
    } catch (const sparring::JobFinishedError&) {
      othersDone = true;
      throw;
    }
  });
  // A rank that failed would leave the others waiting in a collective: end the job.
  if (code != 0 && comm.size() > 1 && !othersDone) job->abort(code);
  return code;
}
