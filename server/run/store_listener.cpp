#include "server/run/store_listener.h"

#include "server/run/sample_rows.h"

namespace affmap::server {

StoreListener::StoreListener(db::Store& store, db::RunId run, const robot::Robot& robot)
    : store_(store), run_(run), robot_(robot) {}

nlohmann::json StoreListener::run_state(const engine::explore::Explorer& explorer,
                                        const robot::Robot& robot) {
  nlohmann::json state = explorer.state();
  state.erase("model");  // the store keeps the classifier itself
  return {{"explorer", std::move(state)}, {"robot", robot.state()}};
}

std::vector<db::Metric> iteration_metrics(const IterationReport& r, std::size_t segments) {
  const auto& q = r.quality;
  const auto& t = r.times;
  auto count = [](std::size_t n) { return std::optional<double>(static_cast<double>(n)); };
  return {{"precision", q ? q->precision : std::nullopt},
          {"recall", q ? q->recall : std::nullopt},
          {"balanced_accuracy", q ? q->balanced_accuracy : std::nullopt},
          {"samples_effect", count(r.samples_effect)},
          {"samples_no_effect", count(r.samples_no_effect)},
          {"components_effect", count(r.components_effect)},
          {"components_no_effect", count(r.components_no_effect)},
          {"segments", count(segments)},
          {"unreachable", count(static_cast<std::size_t>(r.unreachable_before))},
          {"describe_ms", t.describe_ms},
          {"score_ms", t.score_ms},
          {"choose_ms", t.choose_ms},
          {"detect_ms", t.detect_ms},
          {"learn_ms", t.learn_ms},
          {"observe_ms", r.observe_ms},
          {"execute_ms", r.execute_ms},
          {"truth_ms", r.truth_ms}};
}

void StoreListener::on_iteration(const IterationReport& report,
                                 const engine::explore::Explorer& explorer) {
  const engine::explore::Interaction& i = report.interaction;
  db::IterationRecord record;
  record.iteration = i.iteration;
  if (i.sample) {
    record.sample = db::SampleRecord{*i.sample, i.action, i.outcome, stored_details(report)};
  } else {
    record.events.push_back({"run", "not_learnt", stored_details(report), i.iteration});
  }
  record.metrics = iteration_metrics(report, explorer.scene().size());
  record.state = run_state(explorer, robot_);
  record.scene = explorer.scene().observation.cloud;
  store_.append_iteration(run_, record, explorer.model());
}

}  // namespace affmap::server
