// A run that the crash test kills with SIGKILL at random moments: trains a
// CMM model on the seeded synthetic 48-d stream of synthetic_run.h, appends
// each iteration to the store, and prints "ack N" once iteration N is
// committed. Started again on the same file, it resumes the run from the
// store and continues to the requested count (iterations 1..N).
//
//   store_crash_driver --db FILE --iterations N --seed S
//                      [--snapshot-every K] [--dump FILE]
//
// Prints "run ID", "resume N" (the next iteration), "ack N"..., "done";
// --dump writes the final model state and the run-side state as JSON.
// Exit status 0 when done, 1 on an affmap::Error (message on stderr).

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>

#include "db/store.h"
#include "synthetic_run.h"

namespace {

using namespace affmap;

struct Args {
  std::string db, dump;
  std::int64_t iterations = 0;
  std::uint64_t seed = 0;
  int snapshot_every = 10;
};

Args parse(int argc, char** argv) {
  Args a;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string key = argv[i], value = argv[i + 1];
    if (key == "--db") a.db = value;
    else if (key == "--dump") a.dump = value;
    else if (key == "--iterations") a.iterations = std::stoll(value);
    else if (key == "--seed") a.seed = std::stoull(value);
    else if (key == "--snapshot-every") a.snapshot_every = std::stoi(value);
    else throw Error("unknown option " + key);
  }
  if (a.db.empty() || a.iterations <= 0) throw Error("usage: --db FILE --iterations N --seed S");
  return a;
}

db::RunId find_or_create(db::Store& store) {
  for (const db::RunInfo& run : store.list_runs()) {
    if (run.name == "crash") return run.id;
  }
  db::NewRun run;
  run.name = "crash";
  run.config = {{"driver", "store_crash_driver"}};
  run.code_version = "test";
  return store.create_run(run, "driver");
}

int drive(const Args& a) {
  db::StoreOptions options;
  options.snapshot_every = a.snapshot_every;
  auto store = db::Store::open(a.db, options);
  const db::RunId id = find_or_create(*store);
  std::printf("run %lld\n", static_cast<long long>(id));
  std::fflush(stdout);
  const db::RunInfo info = store->run(id);
  db::testing::SyntheticRun run =
      info.status == db::RunStatus::finished
          ? db::testing::SyntheticRun(a.seed, store->load_resume(id))
          : db::testing::SyntheticRun(a.seed, store->begin_run(id, "driver"));
  std::printf("resume %lld\n", static_cast<long long>(run.next_iteration()));
  std::fflush(stdout);
  while (run.next_iteration() <= a.iterations) {
    const db::IterationAck ack = store->append_iteration(id, run.step(), run.model());
    std::printf("ack %lld\n", static_cast<long long>(ack.iteration));
    std::fflush(stdout);
  }
  if (info.status != db::RunStatus::finished) {
    store->set_status(id, db::RunStatus::finished, "driver", "requested count reached");
  }
  if (!a.dump.empty()) {
    const nlohmann::json dump = {{"model", run.model().to_json()},
                                 {"explorer", db::testing::rng_state(run.explorer())},
                                 {"next_iteration", run.next_iteration()}};
    std::ofstream(a.dump) << dump.dump();
  }
  std::printf("done\n");
  std::fflush(stdout);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return drive(parse(argc, argv));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "store_crash_driver: %s\n", e.what());
    return 1;
  }
}
