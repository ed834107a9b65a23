#pragma once
/// @file
/// A sweep: the protocol over many scenes (scene_experiment.h) run as
/// independent tasks by a cluster's scheduler (Slurm job arrays), then
/// collected into the same outputs a local experiment writes, bit for bit.
///
/// The sweep's folder (WORK, shared by the nodes) holds:
///   sweep.json        the plan: what runs, in which stage, the job ids
///   configs/          the presets, copied when the sweep is planned
///   scenes/           OUT/scenes of a local experiment: scene.json and
///                     <affordance>/rep<r>/ (a task's run folder) per scene
///   stores/<scene>/<affordance>-rep<r>.db
///                     each task's store: a copy of the SQLite file the task
///                     writes on its node's local disk (SlurmOptions::scratch),
///                     refreshed every sync_every iterations and when the task
///                     ends; SQLite never writes in WORK
///   slurm/<stage>.sbatch, slurm/logs/<stage>-<n>.log
/// One stage per affordance, in order; a stage whose affordance requires
/// others waits for their stages (afterok), and each of its tasks first
/// writes the scene's best model of each (best.json, as a local experiment
/// chooses it). A task that finds its store unfinished (killed, preempted,
/// requeued, or run again by the collection) resumes it: nothing committed
/// is lost, nothing is run twice.

#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

#include "server/run/scene_experiment.h"
#include "server/run/slurm.h"

namespace affmap::server {

/// Plans the sweep in `work` (which must be empty or absent): copies the
/// presets, writes the scenes, the tasks and the job scripts; `binary` is
/// the affmap the tasks run. Nothing is submitted.
/// @throw affmap::Error as run_scene_experiment() would before any run, or
///        when `work` holds something already
void plan_sweep(const std::string& scenes_spec, const std::vector<SceneSource>& scenes,
                const SceneExperimentOptions& options, const SlurmOptions& slurm, const std::string& binary,
                const std::string& work);

/// Submits the stages of a planned sweep with sbatch, in order, each after
/// the stages it requires; records the job ids in sweep.json and says them
/// on `out`. With `dry_run`, prints the scripts and the sbatch commands
/// instead.
/// @throw affmap::Error with sbatch's message when it refuses a stage (the
///        stages already submitted are recorded)
void submit_sweep(const std::string& work, bool dry_run, std::ostream& out);

/// What a job script runs: element `index` of stage `stage`. Returns the
/// process's exit status: 0 when the task's run is finished (now or
/// before), 1 otherwise. SIGTERM and SIGINT (Slurm's cancel, preemption, time
/// limit) stop the run after the iteration in progress; its store is then
/// copied to WORK and it resumes where it stopped the next time it runs.
/// @throw affmap::Error naming what is wrong with the sweep or the task
int run_sweep_task(const std::string& work, const std::string& stage, int index);

/// Every task's state: Slurm's while it is queued or running, else its
/// store's (finished, failed, stopped, not started...), its iterations and
/// its figures so far; then the count of each state.
/// @throw affmap::Error when `work` holds no sweep
void print_sweep_progress(const std::string& work, std::ostream& out);

/// Builds the local experiment's outputs in `work` (summary.csv per scene,
/// curves, best.json, the affordances figures, pooled.csv,
/// pooled_summary.csv, pooled curves) from the tasks' stores; tasks that are
/// not finished (failed to start, cancelled, preempted) are run here first,
/// resumed from their stores, on `jobs` threads. With `lab_db`, every
/// task's run is then imported into that store (Store::import_runs: a run
/// imported before is skipped), so that the server shows the whole sweep.
/// @throw affmap::Error as run_scene_experiment()
void collect_sweep(const std::string& work, int jobs, const std::string& lab_db = "");

}  // namespace affmap::server
