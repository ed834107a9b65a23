#include "server/run/csv_outputs.h"

#include <cstdio>
#include <filesystem>
#include <optional>

#include "engine/core/error.h"

namespace affmap::server {
namespace {

std::string number(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", v);
  return text;
}

std::string optional_number(const std::optional<double>& v) { return v ? number(*v) : ""; }

std::ofstream open(const std::filesystem::path& path, bool append) {
  std::ofstream out(path, append ? std::ios::app : std::ios::trunc);
  if (!out) throw Error(path.string() + ": cannot create");
  return out;
}

// A CSV cell: quoted when it holds a comma, a quote or a line break.
std::string cell(const std::string& text) {
  if (text.find_first_of(",\"\n\r") == std::string::npos) return text;
  std::string quoted = "\"";
  for (char c : text) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + "\"";
}

}  // namespace

CsvOutputs::CsvOutputs(const std::string& directory, bool append) {
  std::error_code ec;
  std::filesystem::create_directories(directory, ec);
  if (ec) throw Error(directory + ": cannot create the output folder: " + ec.message());
  const std::filesystem::path metrics = std::filesystem::path(directory) / "metrics.csv";
  const std::filesystem::path samples = std::filesystem::path(directory) / "samples.csv";
  const bool headers = !append || !std::filesystem::exists(metrics) || !std::filesystem::exists(samples);
  metrics_ = open(metrics, append && !headers);
  samples_ = open(samples, append && !headers);
  if (!headers) return;
  metrics_ << "iteration,precision,recall,balanced_accuracy,samples_effect,samples_no_effect,"
              "components_effect,components_no_effect,segments,describe_ms,score_ms,choose_ms,"
              "detect_ms,learn_ms,observe_ms,execute_ms\n";
  samples_ << "iteration,segment,primitive,target_x,target_y,target_z,normal_x,normal_y,normal_z,"
              "outcome,reason,label,source,bootstrap,choice_probability,unreachable_before,truth,"
              "target_object\n";
  metrics_.flush();
  samples_.flush();
}

void CsvOutputs::on_iteration(const IterationReport& r, const engine::explore::Explorer& explorer) {
  const auto& t = r.times;
  const std::optional<engine::explore::Quality>& q = r.quality;
  metrics_ << r.interaction.iteration << ',' << (q ? optional_number(q->precision) : "") << ','
           << (q ? optional_number(q->recall) : "") << ','
           << (q ? optional_number(q->balanced_accuracy) : "") << ',' << r.samples_effect << ','
           << r.samples_no_effect << ',' << r.components_effect << ',' << r.components_no_effect
           << ',' << explorer.scene().size() << ',' << number(t.describe_ms) << ','
           << number(t.score_ms) << ',' << number(t.choose_ms) << ',' << number(t.detect_ms) << ','
           << number(t.learn_ms) << ',' << number(r.observe_ms) << ',' << number(r.execute_ms)
           << '\n';
  const core::Action& a = r.interaction.action;
  const auto& sample = r.interaction.sample;
  samples_ << r.interaction.iteration << ',' << a.segment_id << ',' << core::to_string(a.primitive)
           << ',' << number(a.target.x()) << ',' << number(a.target.y()) << ','
           << number(a.target.z()) << ',' << number(a.normal.x()) << ',' << number(a.normal.y())
           << ',' << number(a.normal.z()) << ',' << core::to_string(r.interaction.outcome.status)
           << ',' << cell(r.interaction.outcome.reason) << ','
           << (sample ? std::to_string(core::to_int(sample->label)) : "") << ','
           << (sample ? std::string(core::to_string(sample->source)) : "") << ','
           << (r.interaction.bootstrap ? 1 : 0) << ',' << number(r.interaction.choice_probability)
           << ',' << r.unreachable_before << ','
           << (r.target_truth ? std::to_string(*r.target_truth ? 1 : 0) : "") << ','
           << cell(r.target_object) << '\n';
  metrics_.flush();
  samples_.flush();
  if (!metrics_ || !samples_) throw Error("writing the run's CSV files failed (disk full?)");
}

}  // namespace affmap::server
