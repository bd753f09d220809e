// `mural`: the MuRAL Cluster command line.
#include "base/flags.h"
#include "cli/agent_commands.h"
#include "cli/bench_commands.h"
#include "cli/cluster_command.h"
#include "cli/job_commands.h"
#include "cli/plan_commands.h"
#include "cli/run_command.h"
#include "cli/sim_commands.h"
#include "cli/spec_commands.h"
#include "cli/trial_command.h"

int main(int argc, char** argv) {
  CLI::App root("MuRAL Cluster: learn to apply multi-agent soccer plans (MuRAL-PL).", "mural");
  mural::flags::Configure(root);
  mural::cli::AddPlanCommand(root);
  mural::cli::AddSimCommand(root);
  mural::cli::AddBenchCommand(root);
  mural::cli::AddAgentCommand(root);
  mural::cli::AddTrainerCommand(root);
  mural::cli::AddTrialCommand(root);
  mural::cli::AddRunCommand(root);
  mural::cli::AddSpecCommand(root);
  mural::cli::AddJobCommand(root);
  mural::cli::AddWorkersCommand(root);
  mural::cli::AddClusterCommand(root);
  mural::flags::Group(root);
  return mural::flags::Run(root, argc, argv);
}
