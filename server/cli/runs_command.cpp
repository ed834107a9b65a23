#include "server/cli/runs_command.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "engine/core/error.h"
#include "server/run/run_export.h"

namespace affmap::server::cli {
namespace {

using nlohmann::json;

std::string status_line(const db::RunInfo& r) {
  char line[512];
  std::string tags;
  for (const auto& t : r.tags) tags += (tags.empty() ? "" : ",") + t;
  std::snprintf(line, sizeof(line), "%-5lld %-24s %-12s %6lld %7lld  %-24s %s",
                static_cast<long long>(r.id), r.name.substr(0, 24).c_str(),
                std::string(db::to_string(r.status)).c_str(),
                static_cast<long long>(r.iteration_count), static_cast<long long>(r.sample_count),
                r.updated_at.c_str(), tags.c_str());
  return line;
}

}  // namespace

void list_runs(db::Store& store, bool as_json, std::ostream& out) {
  const auto runs = store.list_runs();
  if (as_json) {
    json all = json::array();
    for (const auto& r : runs) all.push_back(stored_run_json(r));
    out << all.dump(1) << "\n";
    return;
  }
  out << "ID    NAME                     STATUS        ITER SAMPLES  UPDATED (UTC)            TAGS\n";
  for (const auto& r : runs) out << status_line(r) << "\n";
}

void show_run(db::Store& store, db::RunId id, bool as_json, std::ostream& out) {
  const db::RunInfo run = store.run(id);
  const auto metrics = store.metrics(id);
  const auto labels = store.label_history(id);
  const auto events = store.events(id);
  json last = json::object();
  for (const auto& m : metrics) {
    if (m.iteration == run.iteration_count - 1) {
      last[m.metric.name] = m.metric.value ? json(*m.metric.value) : json();
    }
  }
  if (as_json) {
    json j = stored_run_json(run);
    j["last_metrics"] = last;
    j["label_corrections"] = labels.size();
    j["events"] = json::array();
    for (const auto& e : events) j["events"].push_back(stored_event_json(e));
    out << j.dump(1) << "\n";
    return;
  }
  out << "run " << run.id << ": " << run.name << "\n"
      << "status:       " << db::to_string(run.status)
      << (run.status_reason.empty() ? "" : " (" + run.status_reason + ")") << "\n"
      << "iterations:   " << run.iteration_count << " (" << run.sample_count << " samples, "
      << labels.size() << " label corrections)\n"
      << "created:      " << run.created_at << "\n"
      << "updated:      " << run.updated_at << "\n"
      << "heartbeat:    " << run.heartbeat_at.value_or("-") << "\n"
      << "code version: " << run.code_version << "\n";
  if (!run.notes.empty()) out << "notes:        " << run.notes << "\n";
  out << "config:       " << run.config.dump() << "\n";
  if (!last.empty()) out << "last metrics: " << last.dump() << "\n";
  out << "events:\n";
  for (const auto& e : events) {
    out << "  " << e.at << "  " << e.event.origin << "  " << e.event.kind << "  "
        << e.event.detail.dump() << "\n";
  }
}

void add_runs_command(CLI::App& app) {
  CLI::App* runs = app.add_subcommand("runs", "Runs kept in the SQLite store");
  runs->require_subcommand(1);
  runs->fallthrough();
  auto db_path = std::make_shared<std::string>("affmap.db");
  runs->add_option("--db", *db_path, "the store (SQLite file)")->capture_default_str();

  auto as_json = std::make_shared<bool>(false);
  CLI::App* list = runs->add_subcommand("list", "One line per run, newest first");
  list->add_flag("--json", *as_json, "print a JSON array instead");
  list->callback([=] {
    list_runs(*db::Store::open_reader(*db_path), *as_json, std::cout);
  });

  auto id = std::make_shared<db::RunId>(0);
  CLI::App* show = runs->add_subcommand("show", "A run's status, counts, metrics and events");
  show->add_option("ID", *id, "run id")->required();
  show->add_flag("--json", *as_json, "print JSON instead");
  show->callback([=] { show_run(*db::Store::open_reader(*db_path), *id, *as_json, std::cout); });

  auto format = std::make_shared<std::string>();
  auto out_dir = std::make_shared<std::string>();
  CLI::App* exp = runs->add_subcommand("export", "Write a run to CSV or JSON files");
  exp->add_option("ID", *id, "run id")->required();
  exp->add_option("--format", *format, "csv or json")->required()->check(CLI::IsMember({"csv", "json"}));
  exp->add_option("--out", *out_dir, "folder to write into (created if missing)")->required();
  exp->callback([=] {
    for (const auto& path : export_run(*db::Store::open_reader(*db_path), *id,
                                       parse_export_format(*format), *out_dir)) {
      std::cout << path << "\n";
    }
  });

  auto files = std::make_shared<std::vector<std::string>>();
  CLI::App* imp = runs->add_subcommand(
      "import",
      "Merge the runs of other stores into --db (new ids; the source file, host and id recorded; a run "
      "imported before is skipped): a sweep's task stores into the lab's one");
  imp->add_option("FILE", *files, "stores to import from (never written)")->required()->check(CLI::ExistingFile);
  imp->callback([=] {
    auto store = db::Store::open(*db_path);
    std::string failed;
    int imported = 0, skipped = 0;
    for (const std::string& file : *files) {
      try {
        for (const db::ImportedRun& r : store->import_runs(file, "cli")) {
          if (r.id) {
            ++imported;
            std::cout << file << ": run " << r.source_id << " (\"" << r.name << "\", " << r.iterations
                      << " iterations) -> run " << *r.id << "\n";
          } else {
            ++skipped;
            std::cout << file << ": run " << r.source_id << " (\"" << r.name << "\") was imported before as run "
                      << *r.already;
            if (r.already_iterations < r.iterations) {
              std::cout << ", with " << r.already_iterations << " of its " << r.iterations
                        << " iterations now: delete run " << *r.already << " to import it again";
            }
            std::cout << "; skipped\n";
          }
        }
      } catch (const Error& e) {
        std::cerr << file << ": not imported: " << e.what() << "\n";
        failed += (failed.empty() ? "" : ", ") + file;
      }
    }
    std::cout << imported << " runs imported, " << skipped << " skipped, into " << *db_path << "\n";
    if (!failed.empty()) throw Error("not imported (see above; the others were): " + failed);
  });

  auto yes = std::make_shared<bool>(false);
  CLI::App* del = runs->add_subcommand("delete", "Delete a run and everything of it");
  del->add_option("ID", *id, "run id")->required();
  del->add_flag("--yes", *yes, "really delete (required)");
  del->callback([=] {
    auto store = db::Store::open(*db_path);
    const db::RunInfo run = store->run(*id);
    if (!*yes) {
      throw Error("refusing to delete run " + std::to_string(run.id) + " (\"" + run.name + "\", " +
                  std::to_string(run.iteration_count) + " iterations) without --yes");
    }
    store->delete_run(*id);
    std::cout << "deleted run " << run.id << " (\"" << run.name << "\", " << run.iteration_count
              << " iterations)\n";
  });
}

}  // namespace affmap::server::cli
