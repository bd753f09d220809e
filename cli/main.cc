// `mural`: the MuRAL Cluster command line.
#include "cli/agent_commands.h"
#include "cli/bench_commands.h"
#include "cli/cluster_command.h"
#include "cli/command.h"
#include "cli/job_commands.h"
#include "cli/plan_commands.h"
#include "cli/run_command.h"
#include "cli/sim_commands.h"
#include "cli/trial_command.h"

int main(int argc, char** argv) {
  mural::cli::Command root{
      .name = "mural",
      .summary = "MuRAL Cluster: learn to apply multi-agent soccer plans (MuRAL-PL)."};
  root.subcommands.push_back(mural::cli::PlanCommand());
  root.subcommands.push_back(mural::cli::SimCommand());
  root.subcommands.push_back(mural::cli::BenchCommand());
  root.subcommands.push_back(mural::cli::AgentCommand());
  root.subcommands.push_back(mural::cli::TrainerCommand());
  root.subcommands.push_back(mural::cli::TrialCommand());
  root.subcommands.push_back(mural::cli::RunCommand());
  root.subcommands.push_back(mural::cli::JobCommand());
  root.subcommands.push_back(mural::cli::WorkersCommand());
  root.subcommands.push_back(mural::cli::ClusterCommand());
  return mural::cli::Dispatch(root, "mural", argc, argv, 1);
}
