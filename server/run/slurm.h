#pragma once
/// @file
/// What affmap asks of a Slurm cluster: job-array scripts, `sbatch` with
/// dependencies, and the states `squeue` reports. The commands are run as
/// they are found in PATH, with this process's environment (SLURM_CONF
/// included), never through a shell.

#include <map>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json_fwd.hpp>

namespace affmap::server {

/// How a sweep's tasks are submitted (`affmap experiment --executor slurm`,
/// or the "slurm" section of a sweep config).
struct SlurmOptions {
  /// sbatch --partition (empty: the cluster's default).
  std::string partition;
  /// sbatch --time, e.g. "2:00:00" (empty: the partition's).
  std::string time_limit;
  /// sbatch --cpus-per-task. Range [1, 256].
  int cpus_per_task = 1;
  /// sbatch --mem, e.g. "4G" (empty: the cluster's default).
  std::string memory;
  /// Further sbatch options, one word each, put in the scripts verbatim
  /// (e.g. "--qos=long", "--requeue").
  std::vector<std::string> sbatch_args;
  /// The node-local folder a task's SQLite file lives in while it runs
  /// (empty: $SLURM_TMPDIR, else $TMPDIR, else /tmp).
  std::string scratch;
  /// Iterations between two copies of a running task's store into the
  /// sweep's folder. Range [1, 100000].
  int sync_every = 25;

  /// @throw affmap::Error naming the option and value
  void validate() const;
};

nlohmann::json to_json(const SlurmOptions& options);
/// @throw affmap::Error on an unknown key or a bad value, naming it ("slurm.<key>")
SlurmOptions slurm_from_json(const nlohmann::json& json);

/// `word` quoted for a POSIX shell (single quotes).
std::string shell_quote(const std::string& word);

/// The text of a job-array script of `tasks` elements (indices 0 to tasks-1)
/// that runs `command` (already a shell command line; SLURM_ARRAY_TASK_ID is
/// the element's index) and writes each element's log to `log_pattern`
/// (sbatch --output, e.g. ".../push-%a.log").
std::string job_array_script(const std::string& job_name, int tasks, const std::string& log_pattern,
                             const SlurmOptions& options, const std::string& command);

/// Submits a script: `sbatch --parsable [--dependency=afterok:A:B
/// --kill-on-invalid-dep=yes] script` (a job whose dependency failed is
/// cancelled, not left pending).
/// @return the job id
/// @throw affmap::Error with sbatch's own message when it refuses, or when
///        sbatch is not found
std::string sbatch(const std::string& script, const std::vector<std::string>& after_ok);

/// The state of every element of these array jobs still known to the
/// controller (`squeue -r`): (job id, array index) → "PENDING", "RUNNING",
/// "COMPLETING"... Elements that have left the queue are absent.
/// @throw affmap::Error when squeue cannot be run or fails
std::map<std::pair<std::string, int>, std::string> queue_states(const std::vector<std::string>& job_ids);

/// A program's exit status and output.
struct CommandResult {
  int status = -1;  ///< exit status, or -1 when it could not be started or was killed
  std::string out, err;
};
/// Runs argv[0] (looked up in PATH) with argv, no shell, and waits.
CommandResult run_command(const std::vector<std::string>& argv);

}  // namespace affmap::server
