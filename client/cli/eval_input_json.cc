#include "client/cli/eval_input_json.h"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace orchard::cli {
namespace {

using nlohmann::json;

// A schema violation at `path`; turned into an InvalidArgument status at the API boundary.
class FieldError : public std::runtime_error {
 public:
  FieldError(const std::string& path, const std::string& what)
      : std::runtime_error((path.empty() ? "document" : path) + ": " + what) {}
};

// A JSON value and where it is in the document, for messages.
class Field {
 public:
  Field(const json& value, std::string path) : value_(value), path_(std::move(path)) {}

  const json& value() const { return value_; }
  const std::string& path() const { return path_; }

  bool Has(const char* key) const {
    return value_.is_object() && value_.contains(key) && !value_.at(key).is_null();
  }
  Field Get(const char* key) const {
    if (!value_.is_object()) throw FieldError(path_, "expected an object");
    if (!Has(key)) throw FieldError(Join(key), "missing");
    return Field(value_.at(key), Join(key));
  }
  std::vector<Field> Items() const {
    if (!value_.is_array()) throw FieldError(path_, "expected an array");
    std::vector<Field> items;
    for (size_t i = 0; i < value_.size(); ++i) {
      items.emplace_back(value_[i], path_ + "[" + std::to_string(i) + "]");
    }
    return items;
  }
  std::string String() const {
    if (!value_.is_string()) throw FieldError(path_, "expected a string");
    return value_.get<std::string>();
  }
  double Number() const {
    if (!value_.is_number()) throw FieldError(path_, "expected a number");
    return value_.get<double>();
  }
  int Integer() const {
    if (!value_.is_number_integer()) throw FieldError(path_, "expected an integer");
    return value_.get<int>();
  }
  bool Boolean() const {
    if (!value_.is_boolean()) throw FieldError(path_, "expected true or false");
    return value_.get<bool>();
  }
  Eigen::Vector3d Vector3() const {
    if (!value_.is_array() || value_.size() != 3) {
      throw FieldError(path_, "expected an array of 3 numbers");
    }
    Eigen::Vector3d v;
    for (int i = 0; i < 3; ++i) {
      if (!value_[i].is_number()) throw FieldError(path_, "expected an array of 3 numbers");
      v[i] = value_[i].get<double>();
    }
    return v;
  }
  std::string OptionalString(const char* key) const { return Has(key) ? Get(key).String() : ""; }

 private:
  std::string Join(const char* key) const { return path_.empty() ? key : path_ + "." + key; }

  const json& value_;
  std::string path_;
};

Eigen::Isometry3d RigidTransform(const Field& field) {
  const char* expected = "expected a 4x4 array of numbers (rows)";
  const json& rows = field.value();
  if (!rows.is_array() || rows.size() != 4) throw FieldError(field.path(), expected);
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r) {
    if (!rows[r].is_array() || rows[r].size() != 4) throw FieldError(field.path(), expected);
    for (int c = 0; c < 4; ++c) {
      if (!rows[r][c].is_number()) throw FieldError(field.path(), expected);
      m(r, c) = rows[r][c].get<double>();
    }
  }
  const Eigen::Matrix3d rotation = m.topLeftCorner<3, 3>();
  const bool rigid =
      m.row(3).isApprox(Eigen::RowVector4d(0, 0, 0, 1), 1e-9) &&
      (rotation.transpose() * rotation).isApprox(Eigen::Matrix3d::Identity(), 1e-4) &&
      rotation.determinant() > 0.0;
  if (!rigid) throw FieldError(field.path(), "not a rigid transform (rotation and translation)");
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.matrix() = m;
  return t;
}

metrics::GroundTruth ParseGroundTruth(const Field& root) {
  metrics::GroundTruth truth;
  for (const Field& tree : root.Get("trees").Items()) {
    truth.trees.push_back(
        {tree.Get("id").String(), tree.OptionalString("row"), tree.Get("position").Vector3()});
  }
  const std::vector<Field> sessions = root.Get("sessions").Items();
  for (size_t s = 0; s < sessions.size(); ++s) {
    const Field& session = sessions[s];
    metrics::TruthSession ts;
    ts.index = session.Has("index") ? session.Get("index").Integer() : static_cast<int>(s);
    ts.date = session.Get("date").String();
    ts.world_from_odom = RigidTransform(session.Get("world_from_odom"));
    for (const Field& fruit : session.Get("fruits").Items()) {
      metrics::TruthFruit f;
      f.id = fruit.Get("id").String();
      f.tree = fruit.OptionalString("tree");
      f.position = fruit.Get("position").Vector3();
      f.diameter_m = fruit.Get("diameter_m").Number();
      f.observable = fruit.Get("observable").Boolean();
      ts.fruits.push_back(std::move(f));
    }
    truth.sessions.push_back(std::move(ts));
  }
  return truth;
}

metrics::EstimatedMap ParseExport(const Field& root) {
  metrics::EstimatedMap map;
  for (const Field& session : root.Get("sessions").Items()) {
    metrics::EstimatedSession es;
    es.id = session.Get("id").String();
    es.date = session.Get("date").String();
    for (const Field& fruit : session.Get("fruits").Items()) {
      metrics::EstimatedFruit f;
      f.id = fruit.Get("id").String();
      f.position = fruit.Get("position").Vector3();
      if (fruit.Has("diameter_m")) {
        const double d = fruit.Get("diameter_m").Number();
        if (d > 0.0) f.diameter_m = d;  // 0: not sized
      }
      f.tree = fruit.OptionalString("tree");
      f.identity = fruit.OptionalString("identity");
      es.fruits.push_back(std::move(f));
    }
    map.sessions.push_back(std::move(es));
  }
  if (root.Has("identities")) {
    for (const Field& identity : root.Get("identities").Items()) {
      metrics::EstimatedIdentity id;
      id.id = identity.Get("id").String();
      for (const Field& member : identity.Get("members").Items()) {
        id.members.push_back({member.Get("session").String(), member.Get("fruit").String()});
      }
      map.identities.push_back(std::move(id));
    }
  }
  return map;
}

template <typename Parse>
auto ParseWith(const json& document, const std::string& source, Parse parse)
    -> absl::StatusOr<decltype(parse(Field(document, "")))> {
  try {
    if (!document.is_object()) throw FieldError("", "expected a JSON object");
    return parse(Field(document, ""));
  } catch (const FieldError& e) {
    return absl::InvalidArgumentError(source + ": " + e.what());
  } catch (const json::exception& e) {  // e.g. a number out of the int range
    return absl::InvalidArgumentError(source + ": " + e.what());
  }
}

absl::StatusOr<json> ReadJsonFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    return absl::NotFoundError("cannot read " + path + ": " + std::strerror(errno));
  }
  std::stringstream content;
  content << in.rdbuf();
  try {
    return json::parse(content.str());
  } catch (const json::parse_error& e) {
    return absl::InvalidArgumentError(path + ": not valid JSON: " + e.what());
  }
}

}  // namespace

absl::StatusOr<metrics::GroundTruth> GroundTruthFromJson(const json& document,
                                                         const std::string& source) {
  return ParseWith(document, source, ParseGroundTruth);
}

absl::StatusOr<metrics::EstimatedMap> EstimatedMapFromJson(const json& document,
                                                           const std::string& source) {
  return ParseWith(document, source, ParseExport);
}

absl::StatusOr<metrics::GroundTruth> ReadGroundTruthFile(const std::string& path) {
  absl::StatusOr<json> document = ReadJsonFile(path);
  if (!document.ok()) return document.status();
  return GroundTruthFromJson(*document, path);
}

absl::StatusOr<metrics::EstimatedMap> ReadExportFile(const std::string& path) {
  absl::StatusOr<json> document = ReadJsonFile(path);
  if (!document.ok()) return document.status();
  return EstimatedMapFromJson(*document, path);
}

}  // namespace orchard::cli
