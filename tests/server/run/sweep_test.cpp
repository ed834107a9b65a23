// What a sweep's tasks are made of: the Slurm options and scripts, the
// commands run without a shell, a run stopped on request and resumed, its
// result read back from its store (and from a copy taken while it ran) equal
// to the result of the same run made in one go. The sweep itself, through a
// real Slurm, is tests/server/sweep/slurm_sweep_test.sh.

#include "server/run/slurm.h"

#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "db/store.h"
#include "db/store_copy.h"
#include "db/store_error.h"
#include "engine/core/error.h"
#include "server/run/headless.h"
#include "tests/support/temp_dir.h"

namespace affmap::server {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const std::string kConfigs = std::string(AFFMAP_SOURCE_DIR) + "/configs/experiments";

std::string error_of(const json& j) {
  try {
    slurm_from_json(j);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(SlurmOptions, RoundTripAndNamedErrors) {
  SlurmOptions o;
  o.partition = "gpu";
  o.time_limit = "1:00:00";
  o.cpus_per_task = 2;
  o.memory = "4G";
  o.sbatch_args = {"--qos=long", "--requeue"};
  o.sync_every = 5;
  const SlurmOptions back = slurm_from_json(to_json(o));
  EXPECT_EQ(to_json(back), to_json(o));
  EXPECT_NE(error_of({{"partion", "x"}}).find("unknown key slurm.partion"), std::string::npos);
  EXPECT_NE(error_of({{"cpus_per_task", 0}}).find("slurm.cpus_per_task must be in [1, 256], got 0"), std::string::npos);
  EXPECT_NE(error_of({{"cpus_per_task", "two"}}).find("slurm.cpus_per_task must be an integer"), std::string::npos);
  EXPECT_NE(error_of({{"sbatch_args", {"requeue"}}}).find("\"requeue\" is not an sbatch option"), std::string::npos);
  EXPECT_NE(error_of({{"sbatch_args", {"--dependency=afterany:3"}}}).find("is set by affmap itself"),
            std::string::npos);
  EXPECT_NE(error_of({{"partition", "a\n#SBATCH --x"}}).find("slurm.partition must be one line"), std::string::npos);
}

TEST(SlurmScript, HoldsTheArrayTheOptionsAndTheCommand) {
  SlurmOptions o;
  o.partition = "cpu";
  o.time_limit = "0:10:00";
  o.memory = "2G";
  o.cpus_per_task = 3;
  o.sbatch_args = {"--requeue"};
  const std::string s = job_array_script("affmap-push", 6, "/w/slurm/logs/push-%a.log", o, "exec-this");
  EXPECT_EQ(s.rfind("#!/bin/bash\n", 0), 0u);
  for (const char* line : {"#SBATCH --array=0-5\n", "#SBATCH --output=/w/slurm/logs/push-%a.log\n",
                           "#SBATCH --cpus-per-task=3\n", "#SBATCH --partition=cpu\n", "#SBATCH --time=0:10:00\n",
                           "#SBATCH --mem=2G\n", "#SBATCH --requeue\n", "#SBATCH --job-name=affmap-push\n",
                           "\nexec exec-this\n"}) {
    EXPECT_NE(s.find(line), std::string::npos) << line << " not in\n" << s;
  }
  // Options left empty are left out (the cluster's defaults).
  EXPECT_EQ(job_array_script("j", 1, "l", SlurmOptions{}, "c").find("--partition"), std::string::npos);
}

TEST(SlurmScript, ShellQuotingKeepsAnyPath) {
  EXPECT_EQ(shell_quote("/a b/c"), "'/a b/c'");
  EXPECT_EQ(shell_quote("it's"), "'it'\\''s'");
  const CommandResult r = run_command({"sh", "-c", "printf %s " + shell_quote("a 'quoted' $HOME word")});
  EXPECT_EQ(r.status, 0);
  EXPECT_EQ(r.out, "a 'quoted' $HOME word");
}

TEST(RunCommand, ExitStatusOutputAndAMissingProgram) {
  const CommandResult ok = run_command({"sh", "-c", "echo out; echo err >&2; exit 3"});
  EXPECT_EQ(ok.status, 3);
  EXPECT_EQ(ok.out, "out\n");
  EXPECT_EQ(ok.err, "err\n");
  const CommandResult missing = run_command({"affmap-no-such-program"});
  EXPECT_EQ(missing.status, -1);
  EXPECT_NE(missing.err.find("affmap-no-such-program"), std::string::npos);
}

TEST(Sbatch, ItsAbsenceIsSaidPlainly) {
  testing::TempDir dir;
  const std::string old_path = std::getenv("PATH") ? std::getenv("PATH") : "";
  setenv("PATH", dir.file("").c_str(), 1);  // no sbatch in an empty folder
  std::string message;
  try {
    sbatch("/nowhere/push.sbatch", {});
  } catch (const Error& e) {
    message = e.what();
  }
  setenv("PATH", old_path.c_str(), 1);
  EXPECT_NE(message.find("sbatch /nowhere/push.sbatch failed to start"), std::string::npos) << message;
  EXPECT_NE(message.find("is Slurm's client installed"), std::string::npos) << message;
}

engine::explore::ExperimentConfig push(std::int64_t iterations) {
  engine::explore::ExperimentConfig c = engine::explore::load_experiment(kConfigs + "/push.json");
  c.iterations = iterations;
  return c;
}

HeadlessOptions quiet(const std::string& db) {
  HeadlessOptions o;
  o.plain_progress = true;
  o.plots = false;
  o.db_path = db;
  return o;
}

/// Asks to stop once `after` iterations were heard.
class Counter final : public RunListener {
 public:
  explicit Counter(int* seen) : seen_(seen) {}
  void on_iteration(const IterationReport&, const engine::explore::Explorer&) override { ++*seen_; }

 private:
  int* seen_;
};

// A run stopped after 3 of 6 iterations, copied while stopped, resumed from
// the copy, gives the result of the run made in one go — every balanced
// accuracy bit for bit, the objects acted on, the labels' agreement.
TEST(StoredResult, AStoppedRunResumedFromACopyEqualsTheRunMadeInOneGo) {
  testing::TempDir dir;
  const ReplicationResult whole = run_to_folder(push(6), RobotChoice{}, kConfigs, dir.file("whole"),
                                                quiet(dir.file("whole.db")));
  ASSERT_EQ(whole.status, "finished") << whole.error;
  {
    const auto store = db::Store::open_reader(dir.file("whole.db"));
    const ReplicationResult read = stored_result(*store, *whole.run_id, whole.dir);
    EXPECT_EQ(read.status, "finished");
    EXPECT_EQ(read.iterations, 6);
    EXPECT_EQ(read.balanced_accuracy, whole.balanced_accuracy);
    EXPECT_EQ(read.target_objects, whole.target_objects);
    EXPECT_EQ(read.labels_with_truth, whole.labels_with_truth);
    EXPECT_EQ(read.labels_agreeing, whole.labels_agreeing);
  }

  int seen = 0;
  HeadlessOptions stopping = quiet(dir.file("part.db"));
  stopping.listeners.push_back([&seen](const OpenedRun&) { return std::make_unique<Counter>(&seen); });
  stopping.stop_requested = [&seen] { return seen >= 3; };
  const ReplicationResult part = run_to_folder(push(6), RobotChoice{}, kConfigs, dir.file("part"), stopping);
  EXPECT_EQ(part.status, "stopped");
  EXPECT_EQ(part.iterations, 3);
  EXPECT_NE(part.error.find("stopped at iteration 3 of 6"), std::string::npos) << part.error;

  db::copy_store(dir.file("part.db"), dir.file("copies/part.db"));
  EXPECT_FALSE(fs::exists(dir.file("copies/part.db-wal")));
  {
    const auto copy = db::Store::open_reader(dir.file("copies/part.db"));
    const db::RunInfo info = copy->run(*part.run_id);
    EXPECT_EQ(info.status, db::RunStatus::stopped);
    EXPECT_EQ(info.iteration_count, 3);
    EXPECT_EQ(stored_result(*copy, *part.run_id, part.dir).status, "stopped");
  }
  const ReplicationResult resumed =
      resume_run(dir.file("copies/part.db"), *part.run_id, 0, dir.file("part"), quiet(""));
  ASSERT_EQ(resumed.status, "finished") << resumed.error;
  const auto store = db::Store::open_reader(dir.file("copies/part.db"));
  const ReplicationResult read = stored_result(*store, *part.run_id, part.dir);
  EXPECT_EQ(read.iterations, 6);
  EXPECT_EQ(read.balanced_accuracy, whole.balanced_accuracy);
  EXPECT_EQ(read.target_objects, whole.target_objects);
  EXPECT_EQ(read.labels_agreeing, whole.labels_agreeing);
}

TEST(CopyStore, RefusesWhatIsNotThereAndReplacesAnOldCopy) {
  testing::TempDir dir;
  EXPECT_THROW(db::copy_store(dir.file("none.db"), dir.file("copy.db")), db::StoreError);
  EXPECT_FALSE(fs::exists(dir.file("copy.db")));
  {
    auto store = db::Store::open(dir.file("a.db"));
    db::NewRun run;
    run.name = "first";
    run.config = json::object();
    run.code_version = "test";
    store->create_run(run, "test");
    db::copy_store(dir.file("a.db"), dir.file("copy.db"));
    run.name = "second";
    store->create_run(run, "test");  // while the writer is open
    db::copy_store(dir.file("a.db"), dir.file("copy.db"));
  }
  const auto copy = db::Store::open_reader(dir.file("copy.db"));
  EXPECT_EQ(copy->list_runs().size(), 2u);
  for (const auto& entry : fs::directory_iterator(dir.file(""))) {
    EXPECT_EQ(entry.path().filename().string().find(".partial-"), std::string::npos) << entry.path();
    EXPECT_EQ(entry.path().filename().string().find(".copy-"), std::string::npos) << entry.path();
  }
}

}  // namespace
}  // namespace affmap::server
