#include "server/run/slurm.h"

#include <poll.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <sstream>

#include <nlohmann/json.hpp>

#include "engine/core/error.h"

extern char** environ;

namespace affmap::server {
namespace {

using nlohmann::json;

const char* const kKeys = "partition, time, cpus_per_task, memory, sbatch_args, scratch, sync_every";

std::string string_field(const json& value, const std::string& key) {
  if (!value.is_string()) throw Error("slurm." + key + " must be a string");
  return value.get<std::string>();
}

int int_field(const json& value, const std::string& key) {
  if (!value.is_number_integer()) throw Error("slurm." + key + " must be an integer");
  const long long n = value.get<long long>();
  if (n < -1000000 || n > 1000000) throw Error("slurm." + key + " is out of range: " + std::to_string(n));
  return static_cast<int>(n);
}

// An option's value goes into a script line: no line break may end it early.
void check_word(const std::string& text, const std::string& what) {
  if (text.find_first_of("\n\r") != std::string::npos) throw Error(what + " must be one line, got \"" + text + "\"");
}

}  // namespace

void SlurmOptions::validate() const {
  if (cpus_per_task < 1 || cpus_per_task > 256) {
    throw Error("slurm.cpus_per_task must be in [1, 256], got " + std::to_string(cpus_per_task));
  }
  if (sync_every < 1 || sync_every > 100000) {
    throw Error("slurm.sync_every must be in [1, 100000], got " + std::to_string(sync_every));
  }
  check_word(partition, "slurm.partition");
  check_word(time_limit, "slurm.time");
  check_word(memory, "slurm.memory");
  check_word(scratch, "slurm.scratch");
  for (const std::string& a : sbatch_args) {
    check_word(a, "slurm.sbatch_args");
    if (a.rfind("-", 0) != 0) throw Error("slurm.sbatch_args: \"" + a + "\" is not an sbatch option (it starts with -)");
    if (a.rfind("--array", 0) == 0 || a.rfind("--dependency", 0) == 0 || a.rfind("--output", 0) == 0) {
      throw Error("slurm.sbatch_args: " + a + " is set by affmap itself (one array per stage, its dependencies, its logs)");
    }
  }
}

json to_json(const SlurmOptions& o) {
  return {{"partition", o.partition}, {"time", o.time_limit},   {"cpus_per_task", o.cpus_per_task},
          {"memory", o.memory},       {"sbatch_args", o.sbatch_args}, {"scratch", o.scratch},
          {"sync_every", o.sync_every}};
}

SlurmOptions slurm_from_json(const json& j) {
  if (!j.is_object()) throw Error("slurm must be an object");
  SlurmOptions o;
  for (const auto& [key, value] : j.items()) {
    if (key == "partition") {
      o.partition = string_field(value, key);
    } else if (key == "time") {
      o.time_limit = string_field(value, key);
    } else if (key == "cpus_per_task") {
      o.cpus_per_task = int_field(value, key);
    } else if (key == "memory") {
      o.memory = string_field(value, key);
    } else if (key == "scratch") {
      o.scratch = string_field(value, key);
    } else if (key == "sync_every") {
      o.sync_every = int_field(value, key);
    } else if (key == "sbatch_args") {
      if (!value.is_array()) throw Error("slurm.sbatch_args must be an array of strings");
      for (const json& a : value) o.sbatch_args.push_back(string_field(a, "sbatch_args[]"));
    } else {
      throw Error("unknown key slurm." + key + " (expected " + kKeys + ")");
    }
  }
  o.validate();
  return o;
}

std::string shell_quote(const std::string& word) {
  std::string out = "'";
  for (char c : word) {
    if (c == '\'') {
      out += "'\\''";
    } else {
      out += c;
    }
  }
  return out + "'";
}

std::string job_array_script(const std::string& job_name, int tasks, const std::string& log_pattern,
                             const SlurmOptions& options, const std::string& command) {
  std::ostringstream s;
  s << "#!/bin/bash\n"
    << "# Written by affmap experiment --executor slurm; submitted with sbatch (affmap adds\n"
    << "# --dependency for a stage that needs another's best models).\n"
    << "#SBATCH --job-name=" << job_name << "\n"
    << "#SBATCH --array=0-" << (tasks - 1) << "\n"
    << "#SBATCH --output=" << log_pattern << "\n"
    << "#SBATCH --ntasks=1\n"
    << "#SBATCH --cpus-per-task=" << options.cpus_per_task << "\n";
  if (!options.partition.empty()) s << "#SBATCH --partition=" << options.partition << "\n";
  if (!options.time_limit.empty()) s << "#SBATCH --time=" << options.time_limit << "\n";
  if (!options.memory.empty()) s << "#SBATCH --mem=" << options.memory << "\n";
  for (const std::string& a : options.sbatch_args) s << "#SBATCH " << a << "\n";
  s << "exec " << command << "\n";
  return s.str();
}

CommandResult run_command(const std::vector<std::string>& argv) {
  CommandResult result;
  int out_pipe[2], err_pipe[2];
  if (pipe(out_pipe) != 0) return result;
  if (pipe(err_pipe) != 0) {
    close(out_pipe[0]);
    close(out_pipe[1]);
    return result;
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, out_pipe[1], 1);
  posix_spawn_file_actions_adddup2(&actions, err_pipe[1], 2);
  posix_spawn_file_actions_addclose(&actions, out_pipe[0]);
  posix_spawn_file_actions_addclose(&actions, err_pipe[0]);
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  close(out_pipe[1]);
  close(err_pipe[1]);
  if (rc != 0) {
    close(out_pipe[0]);
    close(err_pipe[0]);
    result.err = argv[0] + ": " + std::strerror(rc);
    return result;
  }
  pollfd fds[2] = {{out_pipe[0], POLLIN, 0}, {err_pipe[0], POLLIN, 0}};
  std::string* sinks[2] = {&result.out, &result.err};
  int open = 2;
  char buffer[4096];
  while (open > 0) {
    if (poll(fds, 2, -1) < 0) {
      if (errno == EINTR) continue;
      break;
    }
    for (int i = 0; i < 2; ++i) {
      if (fds[i].fd < 0 || (fds[i].revents & (POLLIN | POLLHUP | POLLERR)) == 0) continue;
      const ssize_t n = read(fds[i].fd, buffer, sizeof(buffer));
      if (n > 0) {
        sinks[i]->append(buffer, static_cast<std::size_t>(n));
      } else if (n == 0 || errno != EINTR) {
        close(fds[i].fd);
        fds[i].fd = -1;
        --open;
      }
    }
  }
  for (pollfd& f : fds) {
    if (f.fd >= 0) close(f.fd);
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  result.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

namespace {

std::string trimmed(std::string text) {
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ' || text.back() == '\r')) text.pop_back();
  return text;
}

}  // namespace

std::string sbatch(const std::string& script, const std::vector<std::string>& after_ok) {
  std::vector<std::string> argv = {"sbatch", "--parsable"};
  if (!after_ok.empty()) {
    std::string d = "--dependency=afterok";
    for (const std::string& id : after_ok) d += ":" + id;
    argv.push_back(d);
    // A dependency that can never be met (a task it waits for failed or
    // was cancelled) cancels the job instead of leaving it pending forever.
    argv.push_back("--kill-on-invalid-dep=yes");
  }
  argv.push_back(script);
  const CommandResult r = run_command(argv);
  if (r.status != 0) {
    const std::string why = trimmed(r.err.empty() ? r.out : r.err);
    throw Error("sbatch " + script + " failed" + (r.status < 0 ? " to start" : "") + ": " +
                (why.empty() ? "no message" : why) +
                (r.status < 0 ? " (is Slurm's client installed, and SLURM_CONF set when the config is not in /etc?)" : ""));
  }
  std::string id = trimmed(r.out);
  if (const auto semi = id.find(';'); semi != std::string::npos) id.resize(semi);  // "id;cluster"
  if (id.empty() || id.find_first_not_of("0123456789") != std::string::npos) {
    throw Error("sbatch " + script + " answered \"" + trimmed(r.out) + "\", not a job id");
  }
  return id;
}

std::map<std::pair<std::string, int>, std::string> queue_states(const std::vector<std::string>& job_ids) {
  std::map<std::pair<std::string, int>, std::string> out;
  if (job_ids.empty()) return out;
  std::string list;
  for (const std::string& id : job_ids) list += (list.empty() ? "" : ",") + id;
  // %F array job id, %K array index (or a range for pending elements not
  // yet split, which -r expands), %T state.
  const CommandResult r = run_command({"squeue", "-h", "-r", "-j", list, "-o", "%F %K %T"});
  if (r.status != 0) {
    const std::string why = trimmed(r.err);
    // A job id the controller has already forgotten is not an error of ours.
    if (why.find("Invalid job id") != std::string::npos) return out;
    throw Error("squeue failed: " + (why.empty() ? "no message" : why));
  }
  std::istringstream lines(r.out);
  for (std::string line; std::getline(lines, line);) {
    std::istringstream words(line);
    std::string job, index, state;
    if (!(words >> job >> index >> state)) continue;
    if (index.find_first_not_of("0123456789") != std::string::npos) continue;
    out[{job, std::stoi(index)}] = state;
  }
  return out;
}

}  // namespace affmap::server
