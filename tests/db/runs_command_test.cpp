// `affmap runs`: list, show, export (exact), delete.

#include "server/cli/runs_command.h"

#include <cstring>
#include <filesystem>
#include <sstream>

#include <CLI/CLI.hpp>
#include <gtest/gtest.h>

#include "store_fixture.h"
#include "synthetic_run.h"

namespace affmap::server::cli {
namespace {

using db::testing::SyntheticRun;
using db::testing::TempDir;

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  bool quoted = false;
  for (char c : line) {
    if (c == '"') quoted = !quoted;
    else if (c == ',' && !quoted) {
      out.push_back(cell);
      cell.clear();
    } else {
      cell += c;
    }
  }
  out.push_back(cell);
  return out;
}

class RunsCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = dir_.file("affmap.db");
    store_ = db::Store::open(path_, db::testing::test_options());
    id_ = store_->create_run(db::testing::new_run(), "test");
    store_->begin_run(id_, "test");
    SyntheticRun run(31);
    for (int i = 0; i < 12; ++i) store_->append_iteration(id_, run.step(), run.model());
    const db::StoredSample s = store_->samples(id_)[2];
    store_->relabel_sample(id_, s.id, core::opposite(s.record.sample.label), "operator:ana",
                           "slid, back \"in\" place");
  }

  TempDir dir_;
  std::string path_;
  std::unique_ptr<db::Store> store_;
  db::RunId id_ = 0;
};

TEST_F(RunsCommand, ListAndShow) {
  std::ostringstream text, json, shown;
  list_runs(*store_, false, text);
  const auto lines = lines_of(text.str());
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0].rfind("ID    NAME", 0), 0u);
  EXPECT_EQ(lines[1].rfind("1     push-boxes               running          12      11", 0), 0u)
      << lines[1];
  list_runs(*store_, true, json);
  const auto all = nlohmann::json::parse(json.str());
  ASSERT_EQ(all.size(), 1u);
  EXPECT_EQ(all[0]["iterations"], 12);
  EXPECT_EQ(all[0]["config"]["affordance"], "pushable");
  show_run(*store_, id_, false, shown);
  EXPECT_NE(shown.str().find("iterations:   12 (11 samples, 1 label corrections)"), std::string::npos)
      << shown.str();
  EXPECT_THROW(show_run(*store_, 7, false, shown), db::StoreError);
}

TEST_F(RunsCommand, CsvExportIsExact) {
  const auto files = export_run(*store_, id_, ExportFormat::csv, dir_.file("out"));
  EXPECT_EQ(files.size(), 6u);
  const std::string base = dir_.file("out") + "/run-1/";
  const auto samples = lines_of(affmap::testing::read_text(base + "samples.csv"));
  const auto stored = store_->samples(id_);
  ASSERT_EQ(samples.size(), stored.size() + 1);
  const auto header = split(samples[0]);
  ASSERT_EQ(header.size(), 24u + 48u);
  EXPECT_EQ(header[1], "label");
  EXPECT_EQ(header[22], "shortfall");
  EXPECT_EQ(header[24], "f0");
  for (std::size_t i = 0; i < stored.size(); ++i) {
    const auto cells = split(samples[i + 1]);
    ASSERT_EQ(cells.size(), header.size());
    EXPECT_EQ(cells[0], std::to_string(stored[i].iteration));
    EXPECT_EQ(cells[1], std::to_string(core::to_int(stored[i].record.sample.label)));
    for (int d = 0; d < 48; ++d) {
      const float back = std::strtof(cells[24 + static_cast<std::size_t>(d)].c_str(), nullptr);
      ASSERT_EQ(std::memcmp(&back, &stored[i].record.sample.feature[d], 4), 0) << i << " " << d;
    }
  }
  EXPECT_EQ(split(samples[3])[2], "operator");  // the corrected one
  EXPECT_EQ(split(samples[3])[3], "1");
  EXPECT_EQ(split(samples[2])[3], "0");
  const auto metrics = lines_of(affmap::testing::read_text(base + "metrics.csv"));
  ASSERT_EQ(metrics.size(), 1u + 12u * 3u);
  EXPECT_EQ(metrics[3], "1,undefined,");
  const auto labels = lines_of(affmap::testing::read_text(base + "labels.csv"));
  ASSERT_EQ(labels.size(), 2u);
  EXPECT_NE(labels[1].find(",operator:ana,\"slid, back \"\"in\"\" place\","), std::string::npos)
      << labels[1];
  const auto model = engine::cmm::Model::from_json_string(affmap::testing::read_text(base + "model.json"));
  EXPECT_EQ(model.to_json(), store_->load_resume(id_).model->to_json());
}

TEST_F(RunsCommand, JsonExportHoldsEverything) {
  export_run(*store_, id_, ExportFormat::json, dir_.file("out"));
  const auto all = nlohmann::json::parse(affmap::testing::read_text(dir_.file("out") + "/run-1.json"));
  EXPECT_EQ(all["run"]["iterations"], 12);
  ASSERT_EQ(all["samples"].size(), 11u);
  const auto stored = store_->samples(id_);
  for (int d = 0; d < 48; ++d) {
    EXPECT_EQ(static_cast<float>(all["samples"][5]["feature"][static_cast<std::size_t>(d)].get<double>()),
              stored[5].record.sample.feature[d]);
  }
  EXPECT_EQ(all["metrics"].size(), 36u);
  EXPECT_TRUE(all["metrics"][2]["value"].is_null());
  EXPECT_EQ(all["labels"].size(), 1u);
  EXPECT_EQ(engine::cmm::Model::from_json(all["model"]).to_json(),
            store_->load_resume(id_).model->to_json());
  EXPECT_THROW(parse_export_format("xml"), Error);
}

TEST_F(RunsCommand, DeleteNeedsYesAndAStoppedRun) {
  store_->set_status(id_, db::RunStatus::stopped, "test");
  store_.reset();
  auto parse = [&](std::vector<std::string> args) {
    CLI::App app;
    add_runs_command(app);
    std::reverse(args.begin(), args.end());
    app.parse(args);
  };
  try {
    parse({"runs", "delete", "1", "--db", path_});
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "refusing to delete run 1 (\"push-boxes\", 12 iterations) without --yes");
  }
  EXPECT_EQ(db::Store::open_reader(path_)->list_runs().size(), 1u);
  parse({"runs", "delete", "1", "--yes", "--db", path_});
  EXPECT_TRUE(db::Store::open_reader(path_)->list_runs().empty());
}

}  // namespace
}  // namespace affmap::server::cli
