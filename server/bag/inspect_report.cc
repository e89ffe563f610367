// Copyright 2024 Orchard4D authors.

#include "server/bag/inspect_report.h"

#include <algorithm>
#include <ctime>
#include <utility>

#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "nlohmann/json.hpp"
#include "server/bag/bag_json.h"
#include "server/bag/sensor_profile.h"
#include "server/bag/sensor_profile_file.h"

namespace orchard::bag {
namespace {

std::string HumanBytes(uint64_t bytes) {
  const char* const kUnits[] = {"B", "KiB", "MiB", "GiB", "TiB"};
  double value = static_cast<double>(bytes);
  int unit = 0;
  while (value >= 1024.0 && unit < 4) {
    value /= 1024.0;
    ++unit;
  }
  return unit == 0 ? absl::StrCat(bytes, " B") : absl::StrFormat("%.1f %s", value, kUnits[unit]);
}

std::string UtcTime(int64_t ns) {
  const std::time_t seconds = static_cast<std::time_t>(ns / 1000000000);
  std::tm tm{};
  gmtime_r(&seconds, &tm);
  char text[32];
  std::strftime(text, sizeof(text), "%Y-%m-%d %H:%M:%S", &tm);
  return absl::StrFormat("%s.%03d UTC", text, static_cast<int>((ns / 1000000) % 1000));
}

// A left-aligned text table; numeric columns are right-aligned.
class Table {
 public:
  Table(std::vector<std::string> header, std::vector<bool> right_aligned)
      : right_(std::move(right_aligned)) {
    rows_.push_back(std::move(header));
  }
  void Add(std::vector<std::string> row) { rows_.push_back(std::move(row)); }

  std::string Render(const std::string& indent) const {
    std::vector<size_t> width(rows_.front().size(), 0);
    for (const auto& row : rows_) {
      for (size_t c = 0; c < row.size(); ++c) {
        width[c] = std::max(width[c], row[c].size());
      }
    }
    std::string out;
    for (const auto& row : rows_) {
      std::string line = indent;
      for (size_t c = 0; c < row.size(); ++c) {
        const bool last = c + 1 == row.size();
        const size_t pad = width[c] - row[c].size();
        if (right_[c]) line.append(pad, ' ');
        line += row[c];
        if (!right_[c] && !last) line.append(pad, ' ');
        if (!last) line += "  ";
      }
      while (!line.empty() && line.back() == ' ') line.pop_back();
      absl::StrAppend(&out, line, "\n");
    }
    return out;
  }

 private:
  std::vector<std::vector<std::string>> rows_;
  std::vector<bool> right_;
};

std::string Plural(uint64_t n, const char* one, const char* many) {
  return absl::StrCat(n, " ", n == 1 ? one : many);
}

// ", 1 chunk, uncompressed" or ", 12 chunks, lz4 12 chunks 9.1 MiB -> 3.0 MiB (33%)".
std::string ChunksText(const BagSummary& summary) {
  std::string text = absl::StrCat(", ", Plural(summary.chunk_count, "chunk", "chunks"));
  if (summary.compression.size() == 1 && summary.compression[0].compression == "none") {
    return absl::StrCat(text, ", uncompressed");
  }
  std::vector<std::string> parts;
  for (const ChunkCompressionStats& stats : summary.compression) {
    std::string part =
        absl::StrCat(stats.compression, " ", Plural(stats.chunks, "chunk", "chunks"));
    if (stats.uncompressed_bytes > 0 && stats.compression != "none") {
      absl::StrAppend(&part,
                      absl::StrFormat(" %s -> %s (%.0f%%)", HumanBytes(stats.uncompressed_bytes),
                                      HumanBytes(stats.compressed_bytes),
                                      100.0 * static_cast<double>(stats.compressed_bytes) /
                                          static_cast<double>(stats.uncompressed_bytes)));
    }
    parts.push_back(std::move(part));
  }
  if (!parts.empty()) absl::StrAppend(&text, ", ", absl::StrJoin(parts, ", "));
  return text;
}

}  // namespace

std::string FormatInspectReport(const BagSummary& summary, const BagAssessment& assessment) {
  std::string out = absl::StrCat("bag: ", summary.path, "\n");
  absl::StrAppend(&out, "  ", HumanBytes(summary.size_bytes), ", format ", summary.version, ", ",
                  Plural(summary.topics.size(), "topic", "topics"), ChunksText(summary), "\n");
  if (summary.message_count > 0) {
    absl::StrAppend(&out, "  ", summary.message_count, " messages from ",
                    UtcTime(summary.start_time_ns), " to ", UtcTime(summary.end_time_ns),
                    absl::StrFormat(" (%.3f s)", summary.duration_s()), "\n");
  } else {
    absl::StrAppend(&out, "  no messages\n");
  }

  Table topics({"topic", "type", "messages", "rate Hz", "from s", "to s"},
               {false, false, true, true, true, true});
  for (const TopicSummary& topic : summary.topics) {
    const bool timed = topic.message_count > 0;
    topics.Add(
        {topic.name,
         topic.datatypes.size() > 1 ? absl::StrJoin(topic.datatypes, " + ") : topic.datatype,
         absl::StrCat(topic.message_count),
         topic.rate_hz > 0.0 ? absl::StrFormat("%.2f", topic.rate_hz) : "-",
         timed
             ? absl::StrFormat("%.3f", NanosToSeconds(topic.first_time_ns - summary.start_time_ns))
             : "-",
         timed ? absl::StrFormat("%.3f", NanosToSeconds(topic.last_time_ns - summary.start_time_ns))
               : "-"});
  }
  absl::StrAppend(&out, "\n", topics.Render("  "));

  Table inputs({"pipeline input", "state", "topic", "note"}, {false, false, false, false});
  for (const InputAssessment& input : assessment.inputs) {
    std::string note = input.note;
    if (input.substituted) {
      note = absl::StrCat("found by discovery; ", note);
    }
    if (input.state == InputState::kUsed && !input.substituted) note.clear();
    inputs.Add({input.spec().description, InputStateName(input.state),
                input.topic.empty() ? "-" : input.topic, note});
  }
  absl::StrAppend(&out, "\n", inputs.Render("  "));
  absl::StrAppend(&out, "\n  LiDAR source: ",
                  assessment.lidar_source.empty() ? "none" : assessment.lidar_source,
                  "; segmentation: ", assessment.segmentation_source, "\n");
  if (!assessment.ignored_topics.empty()) {
    absl::StrAppend(
        &out, "  not read by the pipeline: ", absl::StrJoin(assessment.ignored_topics, ", "), "\n");
  }
  if (!assessment.errors.empty()) {
    absl::StrAppend(&out, "\n  errors:\n");
    for (const std::string& error : assessment.errors) {
      absl::StrAppend(&out, "    - ", error, "\n");
    }
  }
  if (!assessment.warnings.empty()) {
    absl::StrAppend(&out, "\n  warnings:\n");
    for (const std::string& warning : assessment.warnings) {
      absl::StrAppend(&out, "    - ", warning, "\n");
    }
  }
  absl::StrAppend(&out, "\n  result: ",
                  assessment.processable ? "can be processed" : "CANNOT be processed", "\n");
  return out;
}

int RunInspect(const std::vector<std::string>& bags, const std::string& calibration_file, bool json,
               std::ostream& out, std::ostream& err) {
  if (bags.empty()) {
    err << "orchard inspect: no bag given (usage: orchard inspect BAG... "
           "[--calibration FILE])\n";
    return kInspectUsageError;
  }
  SensorProfile profile = SensorProfile::OrchardRig();
  if (!calibration_file.empty()) {
    absl::StatusOr<SensorProfile> loaded = LoadSensorProfile(calibration_file);
    if (!loaded.ok()) {
      err << "orchard inspect: " << loaded.status().message() << "\n";
      return kInspectUsageError;
    }
    profile = *std::move(loaded);
  }

  int code = kInspectOk;
  nlohmann::json documents = nlohmann::json::array();
  for (size_t i = 0; i < bags.size(); ++i) {
    const std::string& path = bags[i];
    absl::StatusOr<BagSummary> summary = InspectBag(path, profile);
    if (!summary.ok()) {
      code = kInspectUnprocessable;
      err << "orchard inspect: " << summary.status().message() << "\n";
      if (json) {
        documents.push_back(ErrorToJson(path, summary.status()));
      } else {
        out << (i > 0 ? "\n" : "") << "bag: " << path << "\n  error: " << summary.status().message()
            << "\n";
      }
      continue;
    }
    const BagAssessment assessment = Assess(*summary, profile);
    if (absl::Status ready = CheckProcessable(assessment); !ready.ok()) {
      code = kInspectUnprocessable;
      err << "orchard inspect: " << ready.message() << "\n";
    }
    if (json) {
      documents.push_back(ToJson(*summary, assessment));
    } else {
      out << (i > 0 ? "\n" : "") << FormatInspectReport(*summary, assessment);
    }
  }
  if (json) {
    const nlohmann::json document = {{"bags", documents}};
    out << document.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
  }
  out.flush();
  return code;
}

}  // namespace orchard::bag
