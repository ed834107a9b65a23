#include "server/run/csv_outputs.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <optional>

#include "engine/core/error.h"
#include "server/run/sample_rows.h"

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

/// The feature dimension an existing samples.csv was written with (its f
/// columns), or nullopt when it has no header.
std::optional<std::size_t> written_dimension(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::string header;
  if (!std::getline(in, header) || header.empty()) return std::nullopt;
  std::size_t count = 0;
  for (std::size_t at = header.find(",f"); at != std::string::npos; at = header.find(",f", at + 2)) {
    const std::size_t end = header.find(',', at + 1);
    const std::string name = header.substr(at + 1, end == std::string::npos ? std::string::npos : end - at - 1);
    if (name.size() > 1 && name.find_first_not_of("0123456789", 1) == std::string::npos) ++count;
  }
  return count;
}

/// Whether an existing CSV file's header names this column.
bool has_column(const std::filesystem::path& path, const std::string& column) {
  std::ifstream in(path);
  std::string header;
  if (!std::getline(in, header)) return false;
  for (std::size_t at = 0, next; at <= header.size(); at = next + 1) {
    next = std::min(header.find(',', at), header.size());
    if (header.compare(at, next - at, column) == 0) return true;
  }
  return false;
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
  if (append && !headers) {
    samples_dimension_ = written_dimension(samples);
    metrics_truth_ms_ = has_column(metrics, "truth_ms");
  }
  samples_ = open(samples, append && !headers);
  if (!headers) return;
  metrics_ << "iteration,precision,recall,balanced_accuracy,samples_effect,samples_no_effect,"
              "components_effect,components_no_effect,segments,describe_ms,score_ms,choose_ms,"
              "detect_ms,learn_ms,observe_ms,execute_ms,truth_ms\n";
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
           << number(t.learn_ms) << ',' << number(r.observe_ms) << ',' << number(r.execute_ms);
  if (metrics_truth_ms_) metrics_ << ',' << number(r.truth_ms);
  metrics_ << '\n';
  // The samples' header waits for the first row, which knows the feature's
  // dimension.
  if (!samples_dimension_) {
    const auto& sample = r.interaction.sample;
    samples_dimension_ = sample ? static_cast<std::size_t>(sample->feature.size())
                                : static_cast<std::size_t>(explorer.scene().features.rows());
    samples_ << samples_csv_header(*samples_dimension_);
  }
  samples_ << samples_csv_line(sample_row(r), *samples_dimension_);
  metrics_.flush();
  samples_.flush();
  if (!metrics_ || !samples_) throw Error("writing the run's CSV files failed (disk full?)");
}

}  // namespace affmap::server
